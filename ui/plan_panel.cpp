#include "ui/plan_panel.h"

#include <imgui.h>

#include <algorithm>

#include "core/util/log.h"
#include "core/util/progress_line.h"
#include "ui/curves.h"
#include "ui/plot.h"
#include "ui/widgets.h"

namespace pac {

PlanPanel::PlanPanel(double target) : open_at_start_(target > 0.0), scroll_frames_(target > 0.0 ? 3 : 0) {
  if (target > 0.0) target_ = static_cast<float>(target);
}

void PlanPanel::Reload(const std::filesystem::path& folder) {
  posterior_.reset();
  from_.reset();
  load_problem_.clear();
  if (!std::filesystem::exists(folder / "posterior.json")) {
    load_problem_ = "no posterior in " + folder.string() + " yet: fine-tune one, or assume values";
    return;
  }
  try {
    posterior_ = LoadTrainedPosterior(folder);
    from_ = PlanInputsOf(*posterior_, folder);
    // The assumed values start from the posterior's: its KL, its task's kind of cost, its measured rate.
    samples_ = static_cast<int>(from_->inputs.samples_per_env);
    epochs_ = from_->epochs;
    binary_ = from_->inputs.costs_binary;
    kl_ = static_cast<float>(from_->inputs.kl);
    if (from_->rollouts_per_second > 0.0) rate_ = static_cast<float>(from_->rollouts_per_second);
  } catch (const std::exception& e) {
    posterior_.reset();
    load_problem_ = e.what();
    LogWarning(std::string("planner: ") + e.what());
  }
}

void PlanPanel::Draw(const std::string& posterior_folder) {
  // Opened at start: the section scrolled to the panel's top, once its content's height is known.
  if (scroll_frames_ > 0) {
    --scroll_frames_;
    ImGui::SetScrollHereY(0.0f);
  }
  // Both watches are asked every frame (each remembers its own file).
  const bool post_changed = posterior_watch_.Changed(std::filesystem::path(posterior_folder) / "posterior.json");
  const bool cert_changed = certificate_watch_.Changed(std::filesystem::path(posterior_folder) / "certificate.json");
  if (posterior_folder != folder_ || post_changed || cert_changed) {
    folder_ = posterior_folder;
    Reload(folder_);
  }
  if (ImGui::RadioButton("guaranteed success >=", !cost_target_)) cost_target_ = false;
  ImGui::SameLine();
  if (ImGui::RadioButton("cost bound <=", cost_target_)) cost_target_ = true;
  ImGui::SetNextItemWidth(-60);
  ImGui::SliderFloat("target", &target_, 0.01f, 0.99f, "%.3f");
  const bool have_posterior = posterior_.has_value() && from_.has_value();
  if (!have_posterior) assumed_ = true;
  if (!have_posterior) ImGui::BeginDisabled();
  ImGui::Checkbox("assume other values than the posterior's", &assumed_);
  if (!have_posterior) ImGui::EndDisabled();
  PlanInputs in;
  std::optional<long long> current;
  double rate = rate_;
  std::string where;
  if (have_posterior) {
    in = from_->inputs;
    current = posterior_->n_envs;
    if (from_->rollouts_per_second > 0.0) rate = from_->rollouts_per_second;
    where = posterior_->task + " posterior, N = " + std::to_string(posterior_->n_envs) + ", KL " + Sprintf("%.3f", in.kl) + " " +
            from_->sources["kl"];
    if (from_->rates_known) {
      where += Sprintf("; failure rate %.4f, mean cost %.4f ", in.emp_failure, in.emp_cost) + from_->sources["rates"];
    } else {  // said every frame, while the values below are the user's
      ColouredTextWrapped(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), "the posterior's rates are unknown: " + from_->why_not + "; assume values");
      assumed_ = true;
    }
  } else if (!load_problem_.empty()) {
    ImGui::TextWrapped("%s", load_problem_.c_str());
  }
  if (assumed_) {
    ImGui::SetNextItemWidth(90);
    ImGui::InputFloat("KL (nats)", &kl_, 0.0f, 0.0f, "%.3f");
    kl_ = std::clamp(kl_, 0.0f, 1e6f);
    ImGui::Checkbox("the cost is the failure indicator", &binary_);
    ImGui::SetNextItemWidth(90);
    ImGui::InputFloat(binary_ ? "failure rate" : "failure rate##f", &emp_failure_, 0.0f, 0.0f, "%.4f");
    emp_failure_ = std::clamp(emp_failure_, 0.0f, 1.0f);
    if (!binary_) {
      ImGui::SetNextItemWidth(90);
      ImGui::InputFloat("mean cost", &emp_cost_, 0.0f, 0.0f, "%.4f");
      emp_cost_ = std::clamp(emp_cost_, 0.0f, 1.0f);
    }
    in.kl = kl_;
    in.costs_binary = binary_;
    in.emp_failure = emp_failure_;
    in.emp_cost = binary_ ? emp_failure_ : emp_cost_;
    ImGui::SetNextItemWidth(90);
    ImGui::InputFloat("rollouts / s", &rate_, 0.0f, 0.0f, "%.1f");
    rate_ = std::clamp(rate_, 0.01f, 1e7f);
    rate = rate_;
    where = "assumed values";
  }
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("m per env", &samples_, 0);
  samples_ = std::clamp(samples_, 1, 100000);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("epochs##plan", &epochs_, 0);
  epochs_ = std::clamp(epochs_, 1, 100000);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(50);
  ImGui::InputInt("ranks", &ranks_, 0);
  ranks_ = std::clamp(ranks_, 1, 100000);
  in.samples_per_env = samples_;
  const PlanTarget target{cost_target_ ? PlanTarget::Kind::kCost : PlanTarget::Kind::kSuccess, static_cast<double>(target_)};
  ImGui::TextWrapped("%s", where.c_str());
  try {
    const PlanAnswer a = PlanEnvironments(in, target);
    const auto value = [&](const Guarantees& g) { return cost_target_ ? g.cost_bound() : g.guaranteed_success(); };
    if (current) ImGui::Text("at its own N = %lld: %.4f", *current, value(GuaranteesAt(in, *current)));
    std::string answer;
    if (a.reachable) {
      const long long rollouts = PlanRollouts(a.n_envs, samples_, epochs_);
      const double seconds = static_cast<double>(rollouts) / (rate * ranks_);
      answer = Sprintf("N = %lld reaches %s (%.6f; N - 1 gives %.6f): %lld rollouts, %s at %.1f rollouts/s%s", a.n_envs, target.Describe().c_str(),
                       value(a.at), a.n_envs > 1 ? value(GuaranteesAt(in, a.n_envs - 1)) : 0.0, rollouts, FormatDuration(seconds).c_str(), rate,
                       ranks_ > 1 ? Sprintf(" on %d ranks", ranks_).c_str() : "");
      ColouredTextWrapped(ImVec4(0.4f, 0.9f, 0.5f, 1.0f), answer);
    } else {
      answer = a.beyond_limit ? Sprintf("no N reaches %s: the bound tends to %.4f as N grows", target.Describe().c_str(), a.limit)
                              : Sprintf("not within N <= %lld (there %.4f)", a.n_envs, value(a.at));
      ColouredTextWrapped(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), answer);
    }
    if (answer != logged_) {  // once per answer, not per frame: the log (and the tests) see what the panel says
      logged_ = answer;
      LogInfo("planner: " + answer);
    }
    const long long top = std::max<long long>({10 * (a.reachable ? a.n_envs : 100000), current.value_or(1) * 10, 1000});
    PlotSpec plot = GuaranteePlanPlot(PlanCurve(in, 10, std::min<long long>(top, a.max_n), 60), target, current,
                                      a.reachable ? std::optional<long long>(a.n_envs) : std::nullopt);
    plot.title.clear();
    PlotWidget("##plan_curve", plot, 200.0f);
    ImGui::TextDisabled("assumes the KL and the rates stay as they are at the N it answers");
  } catch (const BoundError& e) {
    ColouredTextWrapped(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), e.what());
  }
}

}  // namespace pac
