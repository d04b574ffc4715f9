#include "ui/report.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/learn/posterior.h"
#include "core/learn/prior.h"
#include "core/pacbayes/nes.h"
#include "core/pacbayes/paired.h"
#include "core/render/renderer.h"
#include "core/scene/camera.h"
#include "core/sim/world.h"
#include "core/util/atomic_file.h"
#include "core/util/log.h"
#include "ui/curves.h"
#include "ui/figures.h"
#include "ui/gl_texture.h"
#include "ui/sample_overlay.h"
#include "core/util/error.h"
#include "core/util/json_read.h"
#include "core/util/version.h"

namespace pac {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& file) { return ReadJsonFile(file, "report", "(its pipeline stage has not finished)"); }

// The samples figure's view of an environment (Camera's OpenCV frame): the task's.
Camera SamplesCamera(const Task& task, const EnvSpec& spec, int width, int height) {
  const Viewpoint v = task.SamplesView(spec);
  Camera c;
  c.width = width;
  c.height = height;
  c.near_m = 0.02;
  c.far_m = 30.0;
  c.fov_y_rad = v.fov_y_rad;
  c.X_WC = LookAt(v.eye, v.target, Eigen::Vector3d::UnitZ());
  return c;
}

// A line of a samples panel's legend: a stroke of `width` in `colour`, then `text`.
struct LegendEntry {
  float width;
  ImU32 colour;
  std::string text;
};

// One samples panel at `origin`: the scene image (`camera`'s size), the
// draws shown, a legend box (`title`, then `entries`) and a scale bar on the ground.
void DrawSamplesPanel(ImDrawList* d, ImVec2 origin, const RenderTarget& scene, const Camera& camera, const Task& task, const EnvSpec& spec,
                      const std::vector<SampleDraw>& draws, bool show_prior, bool show_posterior, const std::string& title,
                      const std::vector<LegendEntry>& entries) {
  const auto px = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector2d u = camera.Project(q);
    return ImVec2(origin.x + static_cast<float>(u.x()), origin.y + static_cast<float>(u.y()));
  };
  const ImVec2 size(static_cast<float>(camera.width), static_cast<float>(camera.height));
  d->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), true);
  d->AddImage(ToImTexture(scene.color_texture()), origin, ImVec2(origin.x + size.x, origin.y + size.y), ImVec2(0, 1), ImVec2(1, 0));
  DrawSampleDraws(d, px, draws, show_prior, show_posterior);
  // Legend.
  const float fs = ImGui::GetFontSize();
  float text_w = std::max(ImGui::CalcTextSize(title.c_str()).x, 21.0f * fs);
  for (const LegendEntry& e : entries) text_w = std::max(text_w, 2.0f * fs + 10.0f + ImGui::CalcTextSize(e.text.c_str()).x);
  const ImVec2 box0(origin.x + 8, origin.y + 8);
  const ImVec2 box1(box0.x + text_w + 16.0f, box0.y + static_cast<float>(entries.size() + 1) * (fs + 4.0f) + 10.0f);
  d->AddRectFilled(box0, box1, IM_COL32(255, 255, 255, 225));
  d->AddRect(box0, box1, IM_COL32(120, 120, 120, 255));
  float y = box0.y + 6.0f;
  d->AddText(ImVec2(box0.x + 8, y), IM_COL32(0, 0, 0, 255), title.c_str());
  y += fs + 4.0f;
  for (const LegendEntry& e : entries) {
    d->AddLine(ImVec2(box0.x + 10, y + 0.5f * fs), ImVec2(box0.x + 10 + 2.0f * fs, y + 0.5f * fs), e.colour, e.width);
    d->AddText(ImVec2(box0.x + 18 + 2.0f * fs, y), IM_COL32(0, 0, 0, 255), e.text.c_str());
    y += fs + 4.0f;
  }
  // Scale bar on the ground, along the image's horizontal.
  const ScaleBar bar = task.SamplesScaleBar(spec);
  Eigen::Vector3d right = camera.X_WC.linear().col(0);
  right.z() = 0.0;
  right.normalize();
  const ImVec2 a = px(bar.at), b = px(bar.at + bar.length_m * right);
  const char* label = bar.label.c_str();
  const float label_w = ImGui::CalcTextSize(label).x;
  d->AddRectFilled(ImVec2(a.x - 6, a.y - fs - 10), ImVec2(std::max(b.x, a.x + label_w) + 6, a.y + 8), IM_COL32(255, 255, 255, 210));
  d->AddLine(ImVec2(a.x, a.y), ImVec2(b.x, a.y), IM_COL32(0, 0, 0, 255), 3.0f);
  d->AddLine(ImVec2(a.x, a.y - 5), ImVec2(a.x, a.y + 5), IM_COL32(0, 0, 0, 255), 2.0f);
  d->AddLine(ImVec2(b.x, a.y - 5), ImVec2(b.x, a.y + 5), IM_COL32(0, 0, 0, 255), 2.0f);
  d->AddText(ImVec2(a.x, a.y - fs - 6), IM_COL32(0, 0, 0, 255), label);
  d->PopClipRect();
}

// The scene of environment `spec` as `camera` sees it, drawn into `scene`.
void RenderSamplesScene(Renderer& renderer, const Task& task, const EnvSpec& spec, const Camera& camera, RenderTarget& scene) {
  auto env = task.Make(spec, &renderer);
  std::vector<Eigen::Isometry3d> poses;
  env->world().VisualPoses(poses);
  RenderOptions opts;
  opts.draw_grid = false;
  renderer.Render(camera, poses, opts, scene);
}

std::string TestEnvTitle(const EnvSpec& spec) {
  char title[160];
  std::snprintf(title, sizeof title, "%s, test environment %lld (stream %llu)", spec.task.c_str(), static_cast<long long>(spec.index),
                static_cast<unsigned long long>(spec.seed));
  return title;
}

std::string CountLine(const char* what, int successes, int k, std::optional<double> kl = {}) {
  char b[128];
  if (kl) {
    std::snprintf(b, sizeof b, "%s: %d of %d succeed (KL %.2f)", what, successes, k, *kl);
  } else {
    std::snprintf(b, sizeof b, "%s: %d of %d succeed", what, successes, k);
  }
  return b;
}

// Prior against posterior in one environment, with its legend and a scale bar.
// The environment is built by `task`, with the options the samples ran with (a room file, meshes).
void SamplesFigure(FigureCanvas& canvas, const std::filesystem::path& png, const TrainedPosterior& post, const Task& task,
                   const EnvSpec& spec, const SampleSet& set) {
  const int w = 720, h = 540;
  const Camera camera = SamplesCamera(task, spec, w, h);
  RenderTarget scene;
  RenderSamplesScene(canvas.renderer(), task, spec, camera, scene);
  const ImU32 grey = IM_COL32(90, 90, 90, 255);
  const std::vector<LegendEntry> entries{{1.5f, grey, CountLine("prior", set.prior_successes, set.k)},
                                         {3.0f, grey, CountLine("posterior", set.posterior_successes, set.k, post.kl)},
                                         {3.0f, OutcomeColour(true), "success"},
                                         {3.0f, OutcomeColour(false), "failure"}};
  canvas.Save(png, w, h, [&](ImDrawList* d, ImVec2) {
    DrawSamplesPanel(d, ImVec2(0, 0), scene, camera, task, spec, set.draws, true, true, TestEnvTitle(spec), entries);
  });
}

// The samples figures' rollouts (the scan for the hardest test environments
// and each figure's K prior and K posterior policies) are the report's
// costly part, and a run writes its report again as each task finishes, a
// rerun again: a task's are kept in TASK/posterior/report-samples.json with
// what they depend on (the program's build ID among it: another build may
// roll out otherwise), and reused while all of that is the same and the
// figures are there. Null (always rolled out) for a posterior.json that does
// not name its prior's hash.
nlohmann::json SamplesKey(const TrainedPosterior& post, const std::string& task, const TaskOptions& options, int scan, int samples,
                          int sample_envs) {
  const nlohmann::json m = WithHexPriorHash(post.file.at("metadata"));
  if (!m.is_object() || !m.contains("prior_hash")) return nullptr;
  return {{"software", SoftwareVersion()},     {"build_id", BuildId()}, {"task", task},          {"posterior_hash", post.hash},
          {"prior_hash", m.at("prior_hash")},  {"task_options", TaskOptionsJson(options)},
          {"scan_envs", scan},                 {"samples", samples},    {"sample_envs", sample_envs}};
}

// The kept scan and figures of `key`, or null when there are none to reuse
// (no file, another key, a figure missing, a file that does not parse).
nlohmann::json KeptSamples(const std::filesystem::path& file, const nlohmann::json& key, const std::filesystem::path& out) {
  if (key.is_null() || !std::filesystem::exists(file)) return nullptr;
  try {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(file));
    if (j.at("format") != "pacstudio-report-samples-1" || j.at("key") != key || !j.at("hard").is_array()) return nullptr;
    if (j.at("figures").size() != static_cast<std::size_t>(key.at("sample_envs").get<int>())) return nullptr;
    for (const auto& f : j.at("figures")) {
      const std::string png = f.at("file").get<std::string>();
      if (!std::filesystem::exists(out / png) || !std::filesystem::exists(out / (png.substr(0, png.size() - 4) + ".svg"))) return nullptr;
    }
    return j;
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::string Fixed(double v, int decimals = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// "Not finished yet: a, b. ..." for a report written while the run goes on; empty when none.
std::string PendingSentence(const std::vector<std::string>& pending) {
  if (pending.empty()) return {};
  std::string s = "Not finished yet: ";
  for (std::size_t k = 0; k < pending.size(); ++k) s += (k == 0 ? "" : ", ") + pending[k];
  return s + ". The pipeline rewrites this report as each task finishes.";
}

std::string HtmlEscape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

}  // namespace

void SaveGuaranteePlanFigure(const std::filesystem::path& png, const std::vector<PlanPoint>& curve, const PlanTarget& target,
                             std::optional<long long> current_n, std::optional<long long> answer_n) {
  FigureCanvas canvas;
  canvas.SavePlot(png, 720, 440, GuaranteePlanPlot(curve, target, current_n, answer_n));
}

nlohmann::json WriteReport(const ReportOptions& o) {
  FigureCanvas canvas;
  const auto figures = o.out / "figures";
  // What ran: "the paper preset", or "the regime grasp-expert-30" (a regime's preset is its file).
  const std::string ran = o.regime.empty() ? "the " + o.preset + " preset" : "the regime " + o.regime;
  nlohmann::json results{{"format", "pacstudio-results-1"}, {"preset", o.preset}, {"settings", o.settings}, {"tasks", nlohmann::json::array()},
                         {"pending", o.pending}};
  if (!o.regime.empty()) results["regime"] = o.regime;
  std::ostringstream md, html_tasks;
  md << "| task | N | guaranteed success | cost bound | prior success | posterior success | prior mean cost | posterior mean cost | test environments |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::ostringstream notes;
  for (const std::string& name : o.tasks) {
    const auto dir = o.out / name;
    const auto eval = ReadJson(dir / "posterior" / "results.json");
    const TrainedPosterior post = LoadTrainedPosterior(dir / "posterior", name);
    const auto prior_history = ReadPriorHistory(dir / "prior");
    const auto nes_history = NesTrainer::History(post.file);
    // A guarantee only from a certificate of the posterior as it is on disk.
    const CertificateCheck check = CheckCertificate(dir / "posterior");
    std::optional<double> guaranteed, cost_bound;
    if (check.ok) {
      guaranteed = check.certificate->guaranteed_success();
      cost_bound = check.certificate->cost_bound();
    }
    if (eval.value("posterior_hash", std::string()) != post.hash) {
      throw InputError("report: " + (dir / "posterior" / "results.json").string() + " evaluated another posterior than " +
                               (dir / "posterior" / "posterior.json").string() + " holds now: run eval again");
    }
    const double prior_success = eval.at("prior_success").get<double>(), posterior_success = eval.at("posterior_success").get<double>();
    const double prior_cost = eval.at("prior_mean_cost").get<double>(), posterior_cost = eval.at("posterior_mean_cost").get<double>();
    const long long test_size = eval.at("test_size").get<long long>();
    nlohmann::json row{{"task", name},
                       {"n_envs", post.n_envs},
                       {"prior_success", prior_success},
                       {"posterior_success", posterior_success},
                       {"prior_mean_cost", prior_cost},
                       {"posterior_mean_cost", posterior_cost},
                       {"kl", post.kl},
                       {"best_epoch", post.file.at("best_epoch")},
                       {"posterior_hash", post.hash},
                       {"nes_epochs", nes_history.size()},
                       {"prior_epochs", prior_history.size()},
                       {"test_envs", eval.at("test_envs")},
                       {"test_size", test_size},
                       {"train_stream", eval.at("train_stream")},
                       {"test_stream", eval.at("test_stream")},
                       {"certificate_verified", check.ok}};
    const BoundAttempt* stated = check.ok ? &check.certificate->attempts[static_cast<std::size_t>(check.certificate->stated())] : nullptr;
    if (check.ok) {
      row["guaranteed_success"] = *guaranteed;
      row["cost_bound"] = *cost_bound;
      row["certificate"] = check.certificate->ToJson();
      row["estimator"] = stated->estimator;
      row["guarantee_holds"] = *guaranteed <= posterior_success;
    } else {
      row["certificate_problems"] = check.problems;
    }
    // The paired comparison of eval (absent from results.json files written before it).
    std::optional<PairedComparison> paired;
    if (eval.contains("paired")) {
      paired = PairedFromJson(eval["paired"]);
      row["paired"] = eval["paired"];
    }
    md << "| " << name << " | " << post.n_envs << " | " << (guaranteed ? Fixed(*guaranteed) : std::string("-")) << " | "
       << (cost_bound ? Fixed(*cost_bound) : std::string("-")) << " | " << Fixed(prior_success) << " | " << Fixed(posterior_success) << " | "
       << Fixed(prior_cost) << " | " << Fixed(posterior_cost) << " | " << test_size << " |\n";
    notes << "- " << name << ": test environments " << eval["test_envs"][0].get<long long>() << ".." << eval["test_envs"][1].get<long long>() - 1
          << " of stream " << eval["test_stream"].get<long long>() << "; training environments 0.." << post.n_envs - 1 << " of stream "
          << eval["train_stream"].get<long long>();
    if (post.prior_task != name) {
      row["prior_task"] = post.prior_task;
      notes << "; the prior imitates " << post.prior_task << " demonstrations, whose environments are not " << name << "'s";
    }
    if (stated) {
      const Guarantees& g = stated->guarantees;
      notes << "; certificate verified: " << stated->estimator << " estimator (" << g.samples << " samples, delta " << g.delta << ", delta' "
            << g.delta_prime << (g.costs_binary ? "; the cost is 0 or 1, so one statement" : "; two statements, each with half of each delta")
            << "), both hold with probability " << Fixed(check.certificate->probability_both());
    } else {
      notes << "; no guarantee shown: " << check.Summary();
    }
    notes << ".";
    if (paired) notes << " " << PairedSentence(*paired);
    notes << "\n";
    // Figures.
    nlohmann::json figs = nlohmann::json::array();
    const auto prior_png = figures / (name + "_prior.png");
    canvas.SavePlots(prior_png, 620, 400, {PriorLossPlot(prior_history, name), PriorKlPlot(prior_history)});
    figs.push_back({{"file", "figures/" + prior_png.filename().string()}, {"caption", "The cVAE prior's training curves: reconstruction loss (training, validation) and KL term per epoch."}});
    const auto post_png = figures / (name + "_posterior.png");
    canvas.SavePlots(post_png, 620, 400, {PosteriorSuccessPlot(nes_history, guaranteed, prior_success, posterior_success), PosteriorKlPlot(nes_history)});
    figs.push_back({{"file", "figures/" + post_png.filename().string()},
                    {"caption", "PAC-Bayes fine-tuning by NES: training success and the bound estimate per epoch, the final guarantee and the test successes (dashed); KL to the prior."}});
    // The test environments as the prior's demonstrations had them (imported meshes, a room file).
    const TaskOptions options = ReadPriorTaskOptions(post.prior);
    const auto task = MakeTask(name, options);
    // The samples figures show where fine-tuning has something to do: the
    // test environments hardest for the prior among the first scan_envs
    // (the same K policies as the figures, hence the same counts).
    const int scan = std::max(o.scan_envs, o.sample_envs);
    const auto kept_file = dir / "posterior" / "report-samples.json";
    const nlohmann::json key = SamplesKey(post, name, options, scan, o.samples, o.sample_envs);
    nlohmann::json kept = KeptSamples(kept_file, key, o.out);
    if (kept.is_null()) {
      const std::vector<EnvComparison> ranked = CompareEnvironments(post, kTestStream, 0, scan, o.samples, o.threads, options);
      nlohmann::json hard = nlohmann::json::array(), sample_figs = nlohmann::json::array();
      for (const EnvComparison& e : ranked) {
        hard.push_back({{"env", e.env}, {"prior_successes", e.prior_successes}, {"posterior_successes", e.posterior_successes}});
      }
      for (int i = 0; i < o.sample_envs; ++i) {
        const std::int64_t e = ranked[static_cast<std::size_t>(i)].env;
        const EnvSpec spec = task->Sample(kTestStream, e);
        const SampleSet set = RollOutSamples(post, spec, o.samples, o.threads, options);
        const auto png = figures / (name + "_samples_env" + std::to_string(e) + ".png");
        SamplesFigure(canvas, png, post, *task, spec, set);
        const std::string rank = i == 0 ? "the hardest" : i == 1 ? "the second hardest" : i == 2 ? "the third hardest" : "number " + std::to_string(i + 1);
        sample_figs.push_back({{"file", "figures/" + png.filename().string()},
                               {"caption", std::to_string(o.samples) + " prior policies (thin) and " + std::to_string(o.samples) +
                                               " posterior policies (thick) in test environment " + std::to_string(e) + ", " + rank +
                                               " for the prior of test environments 0.." + std::to_string(scan - 1) + " (prior " +
                                               std::to_string(set.prior_successes) + " / " + std::to_string(o.samples) + ", posterior " +
                                               std::to_string(set.posterior_successes) + " / " + std::to_string(o.samples) +
                                               "): green succeeded, red failed."},
                               {"env", e}, {"prior_successes", set.prior_successes}, {"posterior_successes", set.posterior_successes}});
      }
      kept = {{"format", "pacstudio-report-samples-1"}, {"key", key}, {"hard", hard}, {"figures", sample_figs}};
      if (!key.is_null()) WriteJsonAtomically(kept_file, kept);
    } else {
      LogInfo("report: " + name + ": the samples figures of " + kept_file.string() + " (the same posterior, prior and sizes)");
    }
    row["hard_envs"] = {{"test_envs", {0, scan}}, {"samples", o.samples}, {"envs", kept.at("hard")}};
    for (const auto& f : kept.at("figures")) figs.push_back(f);
    row["figures"] = figs;
    results["tasks"].push_back(row);
    html_tasks << "<section><h2>" << HtmlEscape(name) << "</h2>\n<p>N = " << post.n_envs << " training environments; guaranteed success "
               << (guaranteed ? Fixed(*guaranteed) : std::string("not shown (" + HtmlEscape(check.Summary()) + ")"))
               << (cost_bound ? ", expected cost at most " + Fixed(*cost_bound) : std::string()) << "; success rate of the prior "
               << Fixed(prior_success) << " and of the posterior " << Fixed(posterior_success) << " on " << test_size
               << " test environments (mean cost " << Fixed(prior_cost) << " and " << Fixed(posterior_cost) << "); KL(P || P0) " << Fixed(post.kl)
               << " nats."
               << (paired ? " " + HtmlEscape(PairedSentence(*paired)) : std::string()) << "</p>\n";
    for (const auto& f : figs) {
      // Beside each PNG its SVG, and for plots the CSV of their curves (ui/figures.h).
      const std::string file = f["file"].get<std::string>();
      const std::string stem = file.substr(0, file.size() - 4);
      const bool has_csv = std::filesystem::exists(o.out / (stem + ".csv"));
      html_tasks << "<figure><img src=\"" << file << "\" alt=\"" << HtmlEscape(f["caption"].get<std::string>())
                 << "\"><figcaption>" << HtmlEscape(f["caption"].get<std::string>()) << " (<a href=\"" << stem << ".svg\">SVG</a>"
                 << (has_csv ? ", <a href=\"" + stem + ".csv\">CSV</a>" : std::string()) << ")</figcaption></figure>\n";
    }
    html_tasks << "</section>\n";
    LogInfo("report: " + name + " done");
  }
  const std::string pending = PendingSentence(o.pending);
  if (!pending.empty()) md << "\n" << pending << "\n";
  md << "\n" << notes.str();
  WriteJsonAtomically(o.out / "results.json", results);
  WriteTextAtomically(o.out / "results.md", "# pacstudio results (" + ran + ")\n\n" + md.str());
  // The table again, as HTML.
  std::ostringstream table;
  table << "<table><tr><th>task</th><th>N</th><th>guaranteed success</th><th>cost bound</th><th>prior success</th><th>posterior success</th>"
           "<th>prior mean cost</th><th>posterior mean cost</th><th>test environments</th></tr>\n";
  for (const auto& r : results["tasks"]) {
    table << "<tr><td>" << HtmlEscape(r["task"].get<std::string>()) << "</td><td>" << r["n_envs"].get<long long>() << "</td><td>"
          << (r.contains("guaranteed_success") ? Fixed(r["guaranteed_success"].get<double>()) : std::string("-")) << "</td><td>"
          << (r.contains("cost_bound") ? Fixed(r["cost_bound"].get<double>()) : std::string("-")) << "</td><td>"
          << Fixed(r["prior_success"].get<double>()) << "</td><td>" << Fixed(r["posterior_success"].get<double>()) << "</td><td>"
          << Fixed(r["prior_mean_cost"].get<double>()) << "</td><td>" << Fixed(r["posterior_mean_cost"].get<double>()) << "</td><td>"
          << r["test_size"].get<long long>() << "</td></tr>\n";
  }
  table << "</table>\n";
  const std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>pacstudio results (" + HtmlEscape(ran) +
      ")</title>\n<style>body{font-family:sans-serif;max-width:1320px;margin:2em auto;padding:0 1em;color:#222}"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.35em .8em;text-align:right}"
      "pre{white-space:pre-wrap}td:first-child,th:first-child{text-align:left}figure{display:inline-block;margin:.5em;vertical-align:top;max-width:100%}"
      "img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.9em;color:#555;max-width:720px}</style></head><body>\n"
      "<h1>Generalization guarantees for imitation learning: results</h1>\n<p>Made by " + HtmlEscape(ran) +
      ". The guaranteed success is 1 - C<sub>bound</sub> of the failure indicator (1 - success), the cost bound C<sub>bound</sub> of the task's cost; "
      "where the cost is 0 or 1 (grasp, nav) the two are one statement, elsewhere (push) each is made with half of delta and delta'. "
      "Together they hold with probability at least 1 - delta - delta' (0.99 at the paper's deltas) over the draw of the training environments, "
      "and only a certificate whose hashes match the files on disk is shown. Success rates and mean costs are over the test environments, "
      "whose number the preset fixes before any result is seen.</p>\n" + table.str() + (pending.empty() ? std::string() : "<p><b>" + HtmlEscape(pending) + "</b></p>\n") + "<pre>" + HtmlEscape(notes.str()) + "</pre>\n" + html_tasks.str() +
      "<p>Files: <a href=\"results.json\">results.json</a>, <a href=\"results.md\">results.md</a>.</p>\n</body></html>\n";
  WriteTextAtomically(o.out / "index.html", html);
  return results;
}

namespace {

// One run of a comparison: results.json's row of the task and the posterior it reports.
struct ComparedRun {
  std::filesystem::path dir;
  std::string label;  // the regime's name, or "preset NAME"
  nlohmann::json row;
  TrainedPosterior post;
  std::vector<NesEpochStats> history;
};

std::vector<std::string> RunTasks(const nlohmann::json& results) {
  std::vector<std::string> out;
  for (const auto& t : results.at("tasks")) out.push_back(t.at("task").get<std::string>());
  return out;
}

ComparedRun ReadComparedRun(const std::filesystem::path& dir, const nlohmann::json& results, const std::string& task) {
  ComparedRun r;
  r.dir = dir;
  const auto file = dir / "results.json";
  try {
    r.label = results.contains("regime") ? results.at("regime").get<std::string>() : "preset " + results.value("preset", std::string("?"));
    for (const auto& t : results.at("tasks")) {
      if (t.at("task") == task) r.row = t;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError("compare: " + file.string() + ": " + e.what());
  }
  if (r.row.is_null()) throw InputError("compare: " + file.string() + " has no " + task + " results");
  r.post = LoadTrainedPosterior(dir / task / "posterior", task);
  if (r.row.value("posterior_hash", std::string()) != r.post.hash) {
    throw InputError("compare: " + file.string() + " reports another posterior than " + (dir / task / "posterior" / "posterior.json").string() +
                     " holds now: run the pipeline's eval and report again");
  }
  r.history = NesTrainer::History(r.post.file);
  return r;
}

std::optional<double> RowNumber(const nlohmann::json& row, const char* key) {
  if (!row.contains(key) || !row.at(key).is_number()) return std::nullopt;
  return row.at(key).get<double>();
}

// Both runs' NES curves: training 1 - C_hat and the bound estimate, and KL.
std::vector<PlotSpec> ComparisonCurves(const ComparedRun& a, const ComparedRun& b) {
  PlotSpec success;
  success.title = "PAC-Bayes fine-tuning of the two priors";
  success.x_label = "NES epoch";
  success.y_label = "1 - cost (fraction)";
  success.integer_x = true;
  success.y_min = 0.0;
  success.y_max = 1.02;
  PlotSpec kl;
  kl.title = "posterior's distance from its prior";
  kl.x_label = "NES epoch";
  kl.y_label = "KL(P || P0) (nats)";
  kl.integer_x = true;
  kl.y_min = 0.0;
  const std::pair<const ComparedRun*, ImU32> runs[] = {{&a, plot_colour::kBlue}, {&b, plot_colour::kOrange}};
  for (const auto& [run, colour] : runs) {
    PlotSeries train{run->label + ": training 1 - C_hat", {}, {}, colour, 2.0f};
    PlotSeries bound{run->label + ": estimate 1 - (C_hat + sqrt R)", {}, {}, colour, 2.0f};
    PlotSeries k{run->label, {}, {}, colour, 2.0f};
    bound.dashed = true;
    for (const NesEpochStats& e : run->history) {
      train.x.push_back(e.epoch);
      train.y.push_back(1.0 - e.empirical_cost);
      bound.x.push_back(e.epoch);
      bound.y.push_back(std::max(0.0, e.bound_estimate()));
      k.x.push_back(e.epoch);
      k.y.push_back(e.kl);
    }
    success.series.push_back(train);
    success.series.push_back(bound);
    kl.series.push_back(k);
  }
  return {success, kl};
}

}  // namespace

nlohmann::json WriteComparison(const ComparisonOptions& o) {
  if (o.samples < 1) throw UsageError("compare: --samples must be at least 1");
  const auto read_run = [](const std::filesystem::path& dir) {
    return ReadJsonFile(dir / "results.json", "compare", "(not the folder of a finished pipeline run)");
  };
  const nlohmann::json ra = read_run(o.a), rb = read_run(o.b);
  std::string task = o.task;
  std::vector<std::string> ta, tb;
  try {
    ta = RunTasks(ra);
    tb = RunTasks(rb);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("compare: a results.json without its tasks (" + std::string(e.what()) + ")");
  }
  if (task.empty()) {
    std::vector<std::string> both;
    for (const auto& t : ta) {
      if (std::find(tb.begin(), tb.end(), t) != tb.end()) both.push_back(t);
    }
    if (both.size() != 1) {
      std::string names;
      for (const auto& t : both) names += (names.empty() ? "" : ", ") + t;
      throw UsageError("compare: the two runs share " + (both.empty() ? std::string("no task") : "the tasks " + names) +
                       (both.empty() ? "" : ": name one with --task"));
    }
    task = both.front();
  }
  ComparedRun a = ReadComparedRun(o.a, ra, task), b = ReadComparedRun(o.b, rb, task);
  if (a.label == b.label) {
    a.label += " (first)";
    b.label += " (second)";
  }
  // The same environments for both: the options their priors' demonstrations had (a room file, meshes).
  const TaskOptions options = ReadPriorTaskOptions(a.post.prior);
  if (TaskOptionsJson(options) != TaskOptionsJson(ReadPriorTaskOptions(b.post.prior))) {
    throw InputError("compare: " + o.a.string() + " and " + o.b.string() + " build " + task + "'s environments with other options (" +
                     TaskOptionsJson(options).dump() + " against " + TaskOptionsJson(ReadPriorTaskOptions(b.post.prior)).dump() +
                     "): their policies would not meet the same environments");
  }
  std::vector<std::int64_t> envs = o.envs;
  if (envs.empty()) {
    try {
      for (const auto& f : a.row.value("figures", nlohmann::json::array())) {
        if (f.contains("env")) envs.push_back(f.at("env").get<std::int64_t>());
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError("compare: " + (o.a / "results.json").string() + ": its figures: " + e.what());
    }
    if (envs.empty()) throw UsageError("compare: " + (o.a / "results.json").string() + " has no samples figure to take environments from: name them with --env");
  }
  std::filesystem::create_directories(o.out);
  const auto task_model = MakeTask(task, options);
  FigureCanvas canvas;
  const int w = 600, h = 450;
  const ImU32 grey = IM_COL32(90, 90, 90, 255);
  nlohmann::json env_rows = nlohmann::json::array();
  for (const std::int64_t e : envs) {
    const EnvSpec spec = task_model->Sample(kTestStream, e);
    const SampleSet sa = RollOutSamples(a.post, spec, o.samples, o.threads, options);
    const SampleSet sb = RollOutSamples(b.post, spec, o.samples, o.threads, options);
    const Camera camera = SamplesCamera(*task_model, spec, w, h);
    RenderTarget scene;
    RenderSamplesScene(canvas.renderer(), *task_model, spec, camera, scene);
    const auto png = o.out / (task + "_compare_env" + std::to_string(e) + ".png");
    canvas.Save(png, 2 * w, 2 * h, [&](ImDrawList* d, ImVec2) {
      const std::pair<const ComparedRun*, const SampleSet*> rows[] = {{&a, &sa}, {&b, &sb}};
      for (int r = 0; r < 2; ++r) {
        const ComparedRun& run = *rows[r].first;
        const SampleSet& set = *rows[r].second;
        const ImVec2 left(0.0f, static_cast<float>(r * h)), right(static_cast<float>(w), static_cast<float>(r * h));
        std::vector<LegendEntry> prior_entries{{1.5f, grey, CountLine("prior", set.prior_successes, set.k)}};
        if (r == 0) {
          prior_entries.push_back({3.0f, OutcomeColour(true), "success"});
          prior_entries.push_back({3.0f, OutcomeColour(false), "failure"});
        }
        DrawSamplesPanel(d, left, scene, camera, *task_model, spec, set.draws, true, false, run.label + (r == 0 ? ", " + TestEnvTitle(spec) : ""),
                         prior_entries);
        DrawSamplesPanel(d, right, scene, camera, *task_model, spec, set.draws, false, true, run.label,
                         {{3.0f, grey, CountLine("posterior", set.posterior_successes, set.k, run.post.kl)}});
      }
      d->AddLine(ImVec2(static_cast<float>(w), 0.0f), ImVec2(static_cast<float>(w), static_cast<float>(2 * h)), IM_COL32(255, 255, 255, 255), 3.0f);
      d->AddLine(ImVec2(0.0f, static_cast<float>(h)), ImVec2(static_cast<float>(2 * w), static_cast<float>(h)), IM_COL32(255, 255, 255, 255), 3.0f);
    });
    env_rows.push_back({{"env", e},
                        {"figure", png.filename().string()},
                        {"a", {{"prior_successes", sa.prior_successes}, {"posterior_successes", sa.posterior_successes}}},
                        {"b", {{"prior_successes", sb.prior_successes}, {"posterior_successes", sb.posterior_successes}}}});
    Say("compare: %s test environment %lld: %s prior %d, posterior %d of %d; %s prior %d, posterior %d of %d\n", task.c_str(),
        static_cast<long long>(e), a.label.c_str(), sa.prior_successes, sa.posterior_successes, o.samples, b.label.c_str(), sb.prior_successes,
        sb.posterior_successes, o.samples);
  }
  const auto curves_png = o.out / (task + "_compare_training.png");
  canvas.SavePlots(curves_png, 620, 400, ComparisonCurves(a, b));
  const auto run_json = [](const ComparedRun& r) {
    nlohmann::json j{{"label", r.label},
                     {"folder", r.dir.generic_string()},
                     {"posterior_hash", r.post.hash},
                     {"kl", r.post.kl},
                     {"best_epoch", r.post.epoch},
                     {"nes_epochs", r.history.size()}};
    for (const char* key : {"prior_success", "posterior_success", "guaranteed_success", "cost_bound"}) {
      if (const auto v = RowNumber(r.row, key)) j[key] = *v;
    }
    // The prior's hash as its certificate names it (prior.pt's), where the run has one.
    const nlohmann::json* c = r.row.contains("certificate") ? &r.row.at("certificate") : nullptr;
    if (c && c->is_object() && c->contains("prior") && c->at("prior").is_object() && c->at("prior").contains("hash")) {
      j["prior_hash"] = c->at("prior").at("hash");
    }
    return j;
  };
  nlohmann::json out{{"format", "pacstudio-comparison-1"}, {"task", task},       {"a", run_json(a)},
                     {"b", run_json(b)},                   {"samples", o.samples}, {"test_stream", kTestStream},
                     {"envs", env_rows},                   {"training_figure", curves_png.filename().string()},
                     {"software", SoftwareVersion()}};
  WriteJsonAtomically(o.out / "comparison.json", out);
  return out;
}

}  // namespace pac
