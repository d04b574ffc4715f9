// `pacstudio results DIR...`: the table of finished runs (docs/RESULTS.md's)
// made from the files the runs left, never typed by hand: every run's
// results.json under the folders given is one row per task, its regime found
// by name or by its settings, its demonstrations counted from the prior's
// own record. With --out, the table and its figures (success by regime,
// guarantee against N) are written; with --check, a Markdown file's table
// must hold exactly these rows, and every row's guarantee must hold.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "app/verbs.h"
#include "core/util/error.h"
#include "core/util/json_read.h"
#include "core/util/log.h"
#include "ui/figures.h"
#include "ui/plot.h"
#include "ui/report.h"

namespace pac {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One task of one finished run.
struct Row {
  std::string regime;       // the regime's name, or "preset NAME" where none matches
  std::string task;
  std::string source;       // expert | operator
  std::string demo_task;    // where the demos were recorded (another task: a shifted regime)
  long long demos = 0;      // in the prior's dataset (the expert's or operator's failures are not kept)
  long long n = 0, test = 0;
  double prior = kNaN, posterior = kNaN, p = kNaN, guaranteed = kNaN, cost_bound = kNaN;
  std::string folder;       // the run's folder, as found under the DIR given

  std::string Demos() const {
    std::string d = std::to_string(demos) + " " + source;
    if (demo_task != task) d += ", of " + demo_task;
    return d;
  }
  bool Holds() const { return std::isfinite(guaranteed) && guaranteed <= posterior; }
};

std::string Fixed3(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

// Two significant digits: 0.31, 0.0022, 3.4e-05.
std::string TwoDigits(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2g", v);
  return b;
}

std::string Markdown(const Row& r) {
  std::ostringstream s;
  s << "| `" << r.regime << "` | " << r.task << " | " << r.Demos() << " | " << r.n << " | " << Fixed3(r.prior) << " | " << Fixed3(r.posterior)
    << " | " << TwoDigits(r.p) << " | " << Fixed3(r.guaranteed) << " | " << Fixed3(r.cost_bound) << " | " << r.test << " | `" << r.folder << "` |";
  return s.str();
}

const char* kHeader =
    "| regime | task | demos | N | prior success | posterior success | paired p | 1 - C_bound (success) | cost bound | test envs | files |\n"
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";

// Every pipeline results.json (format pacstudio-results-1) under `dirs`, read once, in path order.
std::map<std::filesystem::path, nlohmann::json> FindRuns(const std::vector<std::string>& dirs) {
  std::map<std::filesystem::path, nlohmann::json> out;
  for (const auto& d : dirs) {
    if (!std::filesystem::is_directory(d)) throw UsageError("results: " + d + " is not a folder");
    for (const auto& e : std::filesystem::recursive_directory_iterator(d)) {
      if (!e.is_regular_file() || e.path().filename() != "results.json") continue;
      nlohmann::json j = ReadJsonFile(e.path(), "results");
      if (j.is_object() && j.value("format", std::string()) == "pacstudio-results-1") out.emplace(e.path(), std::move(j));
    }
  }
  return out;
}

std::vector<Row> ReadRows(const std::vector<std::string>& dirs, const nlohmann::json& regimes) {
  std::vector<Row> rows;
  for (const auto& [file, run] : FindRuns(dirs)) {
    const auto folder = file.parent_path();
    try {
      for (const auto& t : run.at("tasks")) {
        Row r;
        r.task = t.at("task").get<std::string>();
        const nlohmann::json& settings = run.at("settings").at(r.task);
        if (run.contains("regime")) {
          r.regime = run.at("regime").get<std::string>();
        } else {
          // A preset's run whose task ran a regime's settings, key for key (the paper preset's grasp is grasp-expert-300's).
          r.regime = "preset " + run.value("preset", std::string("?"));
          for (const auto& [name, s] : regimes.items()) {
            if (s == settings) r.regime = name;
          }
        }
        r.source = settings.at("demos").value("source", std::string("expert"));
        r.demo_task = settings.at("demos").value("task", r.task);
        const auto prior_json = folder / r.task / "prior" / "prior.json";
        r.demos = IntegerAt<long long>(ReadJsonFile(prior_json, "results").at("dataset"), "demos");
        r.n = IntegerAt<long long>(t, "n_envs");
        r.test = IntegerAt<long long>(t, "test_size");
        r.prior = t.at("prior_success").get<double>();
        r.posterior = t.at("posterior_success").get<double>();
        if (t.contains("paired")) r.p = t.at("paired").at("mcnemar_p").get<double>();
        if (t.value("certificate_verified", false)) {
          r.guaranteed = t.at("guaranteed_success").get<double>();
          r.cost_bound = t.at("cost_bound").get<double>();
        }
        r.folder = folder.generic_string();
        rows.push_back(std::move(r));
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError("results: " + file.string() + ": " + e.what());
    }
  }
  const auto tasks = PaperTasks();
  const auto rank = [&](const std::string& task) { return std::find(tasks.begin(), tasks.end(), task) - tasks.begin(); };
  std::stable_sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
    return std::make_tuple(rank(a.task), a.source, a.demo_task, a.demos, a.n, a.regime) <
           std::make_tuple(rank(b.task), b.source, b.demo_task, b.demos, b.n, b.regime);
  });
  return rows;
}

// The figures: each row's three success rates side by side (prior and
// posterior on the test environments, the guarantee), and per task the
// guarantee and the posterior's test success against N.
void SaveFigures(const std::filesystem::path& out, const std::vector<Row>& rows) {
  FigureCanvas canvas;
  PlotSpec by_regime;
  by_regime.title = "Prior and posterior on the test environments, and the guarantee, by regime";
  by_regime.y_label = "success rate (fraction)";
  by_regime.y_max = 1.0;
  PlotSeries prior{"prior, test success", {}, {}, plot_colour::kBlue, 3.0f};
  PlotSeries posterior{"posterior, test success", {}, {}, plot_colour::kOrange, 3.0f};
  PlotSeries guarantee{"guarantee, 1 - C_bound (probability 0.99)", {}, {}, plot_colour::kGreen, 3.0f};
  for (PlotSeries* s : {&prior, &posterior, &guarantee}) s->connect = false;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    by_regime.x_categories.push_back(r.regime + "\n" + r.task + "\n" + r.Demos() + "\nN = " + std::to_string(r.n));
    const double x = static_cast<double>(i);
    prior.x.push_back(x - 0.15);
    prior.y.push_back(r.prior);
    posterior.x.push_back(x + 0.15);
    posterior.y.push_back(r.posterior);
    guarantee.x.push_back(x + 0.15);
    guarantee.y.push_back(r.guaranteed);
  }
  by_regime.series = {prior, posterior, guarantee};
  const int width = std::max(900, 240 * static_cast<int>(rows.size()));  // room for two regime names of 26 characters side by side
  canvas.SavePlots(out / "success_by_regime.png", width, 520, {by_regime});

  // Against N: one panel per task, a pair of series per kind of demonstrations.
  std::vector<PlotSpec> against_n;
  std::vector<std::string> tasks;
  for (const Row& r : rows) {
    if (std::find(tasks.begin(), tasks.end(), r.task) == tasks.end()) tasks.push_back(r.task);
  }
  // The paper's N (500, 1000, 2000) on every panel, so that a task with runs at one N so far shows where the others will go.
  long long most = 2000;
  for (const Row& r : rows) most = std::max(most, r.n);
  const ImU32 colours[] = {plot_colour::kGreen, plot_colour::kPurple, plot_colour::kBlue, plot_colour::kOrange, plot_colour::kRed};
  for (const std::string& task : tasks) {
    PlotSpec s;
    s.title = task + ": the guarantee against N";
    s.x_label = "N, training environments";
    s.y_label = "success rate (fraction)";
    s.y_max = 1.0;
    s.x_min = 0.0;
    s.x_max = static_cast<double>(most) * 1.05;
    std::map<std::string, std::vector<const Row*>> by_demos;
    std::vector<std::string> order;
    for (const Row& r : rows) {
      if (r.task != task) continue;
      if (!by_demos.count(r.Demos())) order.push_back(r.Demos());
      by_demos[r.Demos()].push_back(&r);
    }
    for (std::size_t k = 0; k < order.size(); ++k) {
      auto group = by_demos[order[k]];
      std::sort(group.begin(), group.end(), [](const Row* a, const Row* b) { return a->n < b->n; });
      PlotSeries g{order[k] + ": 1 - C_bound", {}, {}, colours[k % 5], 2.0f};
      PlotSeries t{order[k] + ": posterior, test", {}, {}, colours[k % 5], 2.0f};
      g.markers = t.markers = true;
      t.dashed = true;
      for (const Row* r : group) {
        g.x.push_back(static_cast<double>(r->n));
        g.y.push_back(r->guaranteed);
        t.x.push_back(static_cast<double>(r->n));
        t.y.push_back(r->posterior);
      }
      s.series.push_back(g);
      s.series.push_back(t);
    }
    against_n.push_back(s);
  }
  if (!against_n.empty()) canvas.SavePlots(out / "guarantee_against_n.png", 560, 440, against_n);
}

// The rows of `file`'s results table: its lines that begin "| `" and have the table's eleven cells.
std::vector<std::string> TableLines(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw UsageError("results --check: cannot read " + file.string());
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) == 0 && std::count(line.begin(), line.end(), '|') == 12) out.push_back(line);
  }
  return out;
}

}  // namespace

int RunResultsVerb(const ResultsVerbOptions& o) {
  const nlohmann::json regimes = AllRegimeSettings();
  const std::vector<Row> rows = ReadRows(o.dirs, regimes);
  if (rows.empty()) throw InputError("results: no finished run (a results.json of the pipeline) under the folders given");
  std::ostringstream table;
  table << kHeader;
  for (const Row& r : rows) table << Markdown(r) << "\n";
  std::printf("%s", table.str().c_str());
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    std::ofstream(std::filesystem::path(o.out) / "table.md") << table.str();
    SaveFigures(o.out, rows);
    Say("results: %zu rows; table.md, success_by_regime.png and guarantee_against_n.png (with .svg and .csv) in %s\n", rows.size(), o.out.c_str());
  }
  std::string missing;
  for (const auto& [name, settings] : regimes.items()) {
    if (std::none_of(rows.begin(), rows.end(), [&](const Row& r) { return r.regime == name; })) missing += (missing.empty() ? "" : ", ") + name;
  }
  if (!missing.empty()) Say("results: the regimes with no finished run under the folders: %s\n", missing.c_str());
  int problems = 0;
  for (const Row& r : rows) {
    if (!r.Holds()) {
      ++problems;
      LogError("results: in " + r.folder + " (" + r.task + ") the guarantee " + Fixed3(r.guaranteed) + " is not at most the posterior's test success " +
               Fixed3(r.posterior) + (std::isfinite(r.guaranteed) ? "" : ": no verified certificate"));
    }
  }
  if (!o.check.empty()) {
    const std::vector<std::string> documented = TableLines(o.check);
    std::set<std::string> made;
    for (const Row& r : rows) made.insert(Markdown(r));
    for (const std::string& line : documented) {
      if (!made.count(line)) {
        ++problems;
        LogError("results --check: " + o.check + " has a row no kept run makes:\n  " + line);
      }
    }
    for (const std::string& line : made) {
      if (std::find(documented.begin(), documented.end(), line) == documented.end()) {
        ++problems;
        LogError("results --check: " + o.check + " lacks the row the files make:\n  " + line);
      }
    }
    if (problems == 0) Say("results --check: %s's %zu rows are what the files make, and every guarantee holds\n", o.check.c_str(), documented.size());
  }
  return problems == 0 ? 0 : 1;
}

int RunCompareVerb(const CompareVerbOptions& o) {
  ComparisonOptions c;
  c.a = o.a;
  c.b = o.b;
  c.out = o.out;
  c.task = o.task;
  c.envs.assign(o.envs.begin(), o.envs.end());
  c.samples = o.samples;
  c.threads = o.threads;
  const nlohmann::json j = WriteComparison(c);
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    Say("compare: %zu figures and comparison.json in %s\n", j.at("envs").size() + 1, o.out.c_str());
  }
  return 0;
}

}  // namespace pac
