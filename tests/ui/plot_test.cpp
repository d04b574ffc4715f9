// The plots' tick values: round numbers covering the range, never a wall of them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_paths.h"
#include "ui/curves.h"
#include "ui/figures.h"
#include "ui/plot.h"

namespace pac {
namespace {

TEST(PlotTest, NiceTicksAreRoundAndCoverTheRange) {
  const auto t = NiceTicks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.2 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(NiceTicks(1.0, 350.0, 4), (std::vector<double>{100.0, 200.0, 300.0}));
  EXPECT_EQ(NiceTicks(1.0, 20.0, 4), (std::vector<double>{5.0, 10.0, 15.0, 20.0}));
  const auto small = NiceTicks(0.0011, 0.0079, 3);  // 0.002, 0.004, 0.006
  ASSERT_EQ(small.size(), 3u);
  EXPECT_NEAR(small.front(), 0.002, 1e-12);
  EXPECT_LE(NiceTicks(-3.0, 1e6, 6).size(), 7u);
  EXPECT_TRUE(NiceTicks(1.0, 1.0, 5).empty());
  EXPECT_TRUE(NiceTicks(2.0, 1.0, 5).empty());
}

// A vacuous bound estimate (below 0) is drawn on the axis and the legend says so; a sound one is drawn as it is.
TEST(PlotTest, APosteriorPlotDrawsAVacuousEstimateAtZeroAndSaysSo) {
  std::vector<NesEpochStats> h(3);
  const double maurer[] = {1.4, 1.02, 0.3};  // bound estimates -0.4, -0.02, 0.7
  for (int i = 0; i < 3; ++i) {
    h[i].epoch = i + 1;
    h[i].empirical_cost = 0.2;
    h[i].maurer = maurer[i];
  }
  const PlotSpec p = PosteriorSuccessPlot(h, 0.55, std::nullopt, std::nullopt);
  ASSERT_GE(p.series.size(), 2u);
  const PlotSeries& estimate = p.series[1];
  ASSERT_EQ(estimate.y.size(), 3u);
  EXPECT_EQ(estimate.y[0], 0.0);
  EXPECT_EQ(estimate.y[1], 0.0);
  EXPECT_NEAR(estimate.y[2], 0.7, 1e-12);
  EXPECT_EQ(estimate.label, "estimate 1 - (C_hat + sqrt R), at 0 where vacuous");
  for (const double y : p.series[0].y) EXPECT_NEAR(y, 0.8, 1e-12);  // the training success, untouched
  h.erase(h.begin(), h.begin() + 2);
  const PlotSpec sound = PosteriorSuccessPlot(h, 0.55, std::nullopt, std::nullopt);
  EXPECT_EQ(sound.series[1].label, "estimate 1 - (C_hat + sqrt R)");
  ASSERT_EQ(sound.series[1].y.size(), 1u);
  EXPECT_NEAR(sound.series[1].y[0], 0.7, 1e-12);
}

std::string Slurp(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Count(const std::string& text, const std::string& re) {
  const std::regex r(re);
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), r), std::sregex_iterator()));
}

// Every plot figure comes with its SVG (the same plots as vectors: each
// curve a polyline of its points, the labels as text) and its CSV (every
// point); a picture's SVG holds the PNG itself.
TEST(PlotTest, FiguresComeWithTheirSvgAndCsv) {
  const auto dir = test::OutputDir("figures_svg");
  PlotSpec a;
  a.title = "success against epochs";
  a.x_label = "NES epoch";
  a.y_label = "success rate (fraction)";
  a.series.push_back({"training", {1, 2, 3, 4}, {0.5, 0.6, 0.65, 0.7}, plot_colour::kBlue});
  a.series.push_back({"bound", {1, 4}, {0.4, 0.4}, plot_colour::kOrange, 2.0f, true});
  PlotSpec b;
  b.title = "KL";
  b.series.push_back({"KL, \"nats\"", {1, 2, 3}, {0.1, std::nan(""), 0.3}, plot_colour::kGreen});
  FigureCanvas canvas;
  const auto png = dir / "plots.png";
  canvas.SavePlots(png, 400, 300, {a, b});
  const cv::Mat image = cv::imread(png.string());
  ASSERT_EQ(image.cols, 800);
  const std::string svg = Slurp(dir / "plots.svg");
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"800\" height=\"300\""), std::string::npos) << svg.substr(0, 200);
  EXPECT_NE(svg.find(">success against epochs</text>"), std::string::npos);
  EXPECT_NE(svg.find(">NES epoch</text>"), std::string::npos);
  EXPECT_NE(svg.find(">KL, &quot;nats&quot;</text>"), std::string::npos);
  // The training curve is the one polyline (of its 4 points): the bound is dashed (short lines), and the KL
  // curve's gap leaves it two runs of one point, which the PNG does not draw either.
  EXPECT_EQ(Count(svg, "<polyline "), 1) << svg;
  EXPECT_EQ(Count(svg, "<polyline points=\"([0-9.]+,[0-9.]+ ){4}\""), 1) << svg;
  const std::string csv = Slurp(dir / "plots.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "plot,series,x,y");
  EXPECT_EQ(Count(csv, "\n"), 1 + 4 + 2 + 3);
  EXPECT_NE(csv.find("\"KL\",\"KL, \"\"nats\"\"\",2,\n"), std::string::npos) << csv;  // the gap: an empty y
  EXPECT_NE(csv.find("\"success against epochs\",\"training\",3,0.65000000000000002\n"), std::string::npos) << csv;
  // A picture: its SVG embeds the PNG's bytes.
  const auto pic = dir / "picture.png";
  canvas.Save(pic, 120, 80, [](ImDrawList* d, ImVec2) { d->AddCircleFilled(ImVec2(60, 40), 20, plot_colour::kRed); });
  const std::string psvg = Slurp(dir / "picture.svg");
  EXPECT_NE(psvg.find("<image width=\"120\" height=\"80\" href=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos) << psvg.substr(0, 300);
}

// A category axis: one tick per category at x = i, its name drawn line by
// line under it (the results verb's regimes), and a series of dots alone,
// with no line between categories.
TEST(PlotTest, CategoriesAreTicksWithTheirNamesAndDotsStandAlone) {
  const auto dir = test::OutputDir("figures_categories");
  PlotSpec s;
  s.title = "by regime";
  s.x_categories = {"grasp\n30 expert", "push-easy\n30 expert\nN = 500"};
  PlotSeries dots{"posterior", {0, 1}, {0.77, 0.98}, plot_colour::kOrange, 3.0f};
  dots.connect = false;
  s.series = {dots};
  FigureCanvas canvas;
  canvas.SavePlots(dir / "categories.png", 400, 300, {s});
  const std::string svg = Slurp(dir / "categories.svg");
  for (const char* line : {">grasp</text>", ">push-easy</text>", ">N = 500</text>"}) EXPECT_NE(svg.find(line), std::string::npos) << line;
  EXPECT_EQ(Count(svg, ">30 expert</text>"), 2) << svg;
  EXPECT_EQ(Count(svg, "<polyline "), 0) << "the dots are not joined";
  EXPECT_GE(Count(svg, "<circle "), 3) << "two dots and the legend's";
  // No numeric tick labels on a category axis.
  EXPECT_EQ(svg.find(">0.5</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">1.0</text>"), std::string::npos);
}

}  // namespace
}  // namespace pac
