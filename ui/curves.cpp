#include "ui/curves.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "core/util/progress_line.h"

namespace pac {
namespace {

// A constant level across the epochs shown.
PlotSeries Level(const std::string& label, double value, int epochs, ImU32 colour) {
  PlotSeries s;
  s.label = label;
  s.x = {1.0, static_cast<double>(std::max(1, epochs))};
  s.y = {value, value};
  s.colour = colour;
  s.dashed = true;
  return s;
}

// A KL term over epochs (the prior's and the posterior's stats both hold epoch and kl).
template <typename Stats>
PlotSpec KlPlot(const std::vector<Stats>& h, const char* title, const char* x_label, const char* y_label) {
  PlotSpec p;
  p.title = title;
  p.x_label = x_label;
  p.y_label = y_label;
  p.integer_x = true;
  p.y_min = 0.0;
  PlotSeries kl{"KL", {}, {}, plot_colour::kPurple};
  for (const auto& e : h) {
    kl.x.push_back(e.epoch);
    kl.y.push_back(e.kl);
  }
  kl.markers = h.size() < 30;
  p.series = {kl};
  return p;
}

// Whether the task's prior learns scores over choices (nav's primitives):
// its loss is then a cross-entropy. Asked every frame by the Prior panel,
// so each task's answer is kept.
bool PriorLossIsCrossEntropy(const std::string& task) {
  if (task.empty()) return false;
  static std::mutex mu;
  static std::map<std::string, bool> known;
  std::lock_guard lock(mu);
  auto it = known.find(task);
  if (it == known.end()) {
    bool categorical = false;
    try {
      categorical = PriorArchFor(task).coding.categorical > 0;
    } catch (const PriorError&) {
    }
    it = known.emplace(task, categorical).first;
  }
  return it->second;
}

}  // namespace

PlotSpec PriorLossPlot(const std::vector<EpochStats>& h, const std::string& task) {
  PlotSpec p;
  p.title = task.empty() ? "cVAE reconstruction" : task + " cVAE reconstruction";
  p.x_label = "epoch";
  p.y_label = PriorLossIsCrossEntropy(task) ? "cross-entropy (nats per step)" : "L_rec per sample (action units)";
  p.integer_x = true;
  p.y_min = 0.0;
  PlotSeries train{"training", {}, {}, plot_colour::kBlue}, valid{"validation", {}, {}, plot_colour::kOrange};
  for (const auto& e : h) {
    train.x.push_back(e.epoch);
    train.y.push_back(e.reconstruction);
    valid.x.push_back(e.epoch);
    valid.y.push_back(e.valid_reconstruction);
  }
  train.markers = valid.markers = h.size() < 30;
  p.series = {train, valid};
  return p;
}

PlotSpec PriorKlPlot(const std::vector<EpochStats>& h) {
  return KlPlot(h, "cVAE KL term", "epoch", "KL to N(0, I) (nats per sample)");
}

PlotSpec PosteriorSuccessPlot(const std::vector<NesEpochStats>& h, std::optional<double> guaranteed, std::optional<double> prior_test,
                              std::optional<double> posterior_test) {
  PlotSpec p;
  p.title = "PAC-Bayes fine-tuning";
  p.x_label = "NES epoch";
  p.y_label = "1 - cost, success rate";
  p.integer_x = true;
  p.y_min = 0.0;
  p.y_max = 1.02;  // a curve at 1 stays visible
  // The training curves are of the cost NES minimises (push: continuous, a
  // near miss costs less than 1); the guarantee is of success itself.
  PlotSeries train{"training 1 - C_hat (mean cost)", {}, {}, plot_colour::kBlue};
  PlotSeries bound{"estimate 1 - (C_hat + sqrt R)", {}, {}, plot_colour::kOrange};
  bool vacuous = false;
  for (const auto& e : h) {
    train.x.push_back(e.epoch);
    train.y.push_back(1.0 - e.empirical_cost);
    bound.x.push_back(e.epoch);
    // Below 0 the estimate guarantees nothing (small N, large KL); drawn on
    // the axis and said so, rather than clipped away with its legend left.
    vacuous = vacuous || e.bound_estimate() < 0.0;
    bound.y.push_back(std::max(0.0, e.bound_estimate()));
  }
  if (vacuous) bound.label += ", at 0 where vacuous";
  train.markers = bound.markers = h.size() < 30;
  p.series = {train, bound};
  const int epochs = h.empty() ? 1 : h.back().epoch;
  if (guaranteed) p.series.push_back(Level("guaranteed success (certificate)", *guaranteed, epochs, plot_colour::kGreen));
  if (posterior_test) p.series.push_back(Level("posterior success, test envs", *posterior_test, epochs, plot_colour::kPurple));
  if (prior_test) p.series.push_back(Level("prior success, test envs", *prior_test, epochs, plot_colour::kRed));
  return p;
}

PlotSpec PosteriorKlPlot(const std::vector<NesEpochStats>& h) {
  return KlPlot(h, "posterior's distance from the prior", "NES epoch", "KL(P || P0) (nats)");
}

PlotSpec GuaranteePlanPlot(const std::vector<PlanPoint>& curve, const PlanTarget& target, std::optional<long long> current_n,
                           std::optional<long long> answer_n) {
  const bool success = target.kind == PlanTarget::Kind::kSuccess;
  PlotSpec p;
  p.title = success ? "guaranteed success against N" : "cost bound against N";
  p.x_label = "training environments N (log10: 3 is 1000)";
  p.y_label = success ? "1 - C_bound (fraction)" : "C_bound of the cost (fraction)";
  PlotSeries s;
  s.label = success ? "1 - C_bound" : "C_bound";
  s.colour = plot_colour::kBlue;
  for (const PlanPoint& q : curve) {
    s.x.push_back(std::log10(static_cast<double>(q.n_envs)));
    s.y.push_back(success ? q.guaranteed_success : q.cost_bound);
  }
  if (s.x.empty()) return p;
  const double x0 = s.x.front(), x1 = s.x.back();
  p.series.push_back(s);
  PlotSeries level;
  level.label = "target " + Sprintf("%g", target.value);
  level.x = {x0, x1};
  level.y = {target.value, target.value};
  level.colour = plot_colour::kOrange;
  level.dashed = true;
  p.series.push_back(level);
  // A vertical mark from the axis' foot to the curve's top at N.
  const auto mark = [&](const std::string& label, long long n, ImU32 colour) {
    PlotSeries m;
    m.label = label;
    const double x = std::log10(static_cast<double>(n));
    m.x = {x, x};
    m.y = {0.0, 1.0};
    m.colour = colour;
    m.thickness = 1.5f;
    p.series.push_back(m);
  };
  if (current_n) mark("this posterior's N = " + std::to_string(*current_n), *current_n, plot_colour::kPurple);
  if (answer_n) mark("planned N = " + std::to_string(*answer_n), *answer_n, plot_colour::kGreen);
  p.y_min = 0.0;
  p.y_max = 1.0;
  p.x_min = x0;
  p.x_max = x1;
  return p;
}

}  // namespace pac
