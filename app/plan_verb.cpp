// plan: the guarantee planner (core/pacbayes/plan.h) on the command line.
// From a posterior (its KL, its certificate's empirical rates, its
// fine-tuning's rollout rate) or from assumed values: the training
// environments N that reach a target guarantee, the rollouts and the time
// they take, or that no N reaches it; optionally the curve as a PNG figure.
#include <cstdio>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>

#include "app/verbs.h"
#include "core/learn/posterior.h"
#include "core/pacbayes/plan.h"
#include "core/util/error.h"
#include "core/util/progress_line.h"
#include "ui/report.h"

namespace pac {

namespace {

// What the planner is asked, from the options: a posterior's values (PlanInputsOf), each overridden by an option given.
struct PlanSetup {
  PlanTarget target;
  PlanInputs inputs;
  int epochs = 50;
  std::optional<double> rate;            // rollouts per second, on one machine
  std::optional<long long> current_n;    // the posterior's N
  std::string task;
  std::map<std::string, std::string> sources;
};

PlanSetup PlanSetupFor(const PlanVerbOptions& o) {
  if (o.target_success.has_value() == o.target_cost.has_value()) {
    throw UsageError("plan: give one target, --target-success S or --target-cost C");
  }
  PlanSetup s;
  s.target = o.target_success ? PlanTarget{PlanTarget::Kind::kSuccess, *o.target_success} : PlanTarget{PlanTarget::Kind::kCost, *o.target_cost};
  s.sources["kl"] = s.sources["rates"] = "";
  if (!o.posterior.empty()) {
    const TrainedPosterior p = LoadTrainedPosterior(o.posterior);
    const PosteriorPlan from = PlanInputsOf(p, o.posterior);
    s.task = p.task;
    s.current_n = p.n_envs;
    s.inputs = from.inputs;
    s.epochs = from.epochs;
    s.sources = from.sources;
    if (from.rollouts_per_second > 0.0) s.rate = from.rollouts_per_second;
    if (!from.rates_known && !o.emp_cost) {
      throw UsageError("plan: " + o.posterior + ": " + from.why_not + ": run 'pacstudio bound --posterior " + o.posterior +
                       " --samples M', or give --emp-failure and --emp-cost");
    }
  } else if (!o.kl || !o.emp_cost) {
    throw UsageError("plan: give --posterior DIR, or --kl K and --emp-cost C (and --emp-failure F where the cost is not the failure indicator)");
  }
  if (o.kl) {
    s.inputs.kl = *o.kl;
    s.sources["kl"] = "assumed (--kl)";
  }
  if (o.emp_cost) {
    // Without a posterior, --emp-cost alone: the cost is the failure indicator; with --emp-failure: two
    // statements. With one, its task says which (a 0/1 cost with another failure rate is refused by the bound).
    s.inputs.emp_cost = *o.emp_cost;
    if (o.posterior.empty()) s.inputs.costs_binary = !o.emp_failure;
    if (!s.inputs.costs_binary && !o.emp_failure) {
      throw UsageError("plan: a " + s.task + " cost is not its failure indicator: give --emp-failure F with --emp-cost");
    }
    s.inputs.emp_failure = o.emp_failure.value_or(*o.emp_cost);
    s.sources["rates"] = std::string("assumed (--emp-cost") + (o.emp_failure ? ", --emp-failure)" : ")");
  } else if (o.emp_failure) {
    throw UsageError("plan: --emp-failure goes with --emp-cost");
  }
  if (o.samples) s.inputs.samples_per_env = *o.samples;
  if (o.delta) s.inputs.delta = *o.delta;
  if (o.delta_prime) s.inputs.delta_prime = *o.delta_prime;
  if (o.epochs) s.epochs = *o.epochs;
  if (o.rate) {
    s.rate = *o.rate;
    s.sources["rate"] = "assumed (--rate)";
  }
  return s;
}

}  // namespace

int RunPlanVerb(const PlanVerbOptions& o) {
  const PlanSetup s = PlanSetupFor(o);
  PlanAnswer a;
  std::optional<Guarantees> now;
  try {
    a = PlanEnvironments(s.inputs, s.target, o.max_n);
    if (s.current_n) now = GuaranteesAt(s.inputs, *s.current_n);
  } catch (const BoundError& e) {
    throw UsageError(std::string("plan: ") + e.what());
  }
  const long long rollouts = PlanRollouts(a.n_envs, s.inputs.samples_per_env, s.epochs);
  const double ranks = static_cast<double>(std::max(1, o.ranks));
  const double seconds = s.rate ? static_cast<double>(rollouts) / (*s.rate * ranks) : -1.0;  // -1: no rate known
  const bool success = s.target.kind == PlanTarget::Kind::kSuccess;
  if (!o.figure.empty()) {
    const long long top = std::max<long long>({10 * a.n_envs, s.current_n.value_or(1) * 10, 1000});
    const auto curve = PlanCurve(s.inputs, 10, std::min<long long>(top, o.max_n), 80);
    SaveGuaranteePlanFigure(o.figure, curve, s.target, s.current_n, a.reachable ? std::optional<long long>(a.n_envs) : std::nullopt);
  }
  if (o.json) {
    nlohmann::json j{{"target", {{"kind", success ? "success" : "cost"}, {"value", s.target.value}}},
                     {"inputs",
                      {{"kl", s.inputs.kl},
                       {"emp_failure", s.inputs.emp_failure},
                       {"emp_cost", s.inputs.emp_cost},
                       {"costs_binary", s.inputs.costs_binary},
                       {"samples_per_env", s.inputs.samples_per_env},
                       {"delta", s.inputs.delta},
                       {"delta_prime", s.inputs.delta_prime},
                       {"epochs", s.epochs}}},
                     {"sources", s.sources},
                     {"answer", a.ToJson()},
                     {"rollouts", rollouts},
                     {"ranks", o.ranks}};
    if (!o.posterior.empty()) j["posterior"] = o.posterior;
    if (!s.task.empty()) j["task"] = s.task;
    if (s.rate) j["rollouts_per_second"] = *s.rate;
    if (s.rate) j["seconds"] = seconds;
    if (now) j["at_current_n"] = {{"n_envs", *s.current_n}, {"guarantees", now->ToJson()}};
    if (!o.figure.empty()) j["figure"] = o.figure;
    std::printf("%s\n", j.dump(2).c_str());
    return a.reachable ? 0 : 1;
  }
  std::printf("plan: %s (delta %g, delta' %g: probability %.4f), %s\n", s.target.Describe().c_str(), s.inputs.delta, s.inputs.delta_prime,
              1.0 - s.inputs.delta - s.inputs.delta_prime,
              o.posterior.empty() ? "from assumed values" : ("for the " + s.task + " posterior " + o.posterior).c_str());
  std::printf("  KL %.4f %s; failure rate %.4f, mean cost %.4f %s; m = %lld rollouts per environment for the final bound%s\n", s.inputs.kl,
              s.sources.at("kl").c_str(), s.inputs.emp_failure, s.inputs.emp_cost, s.sources.at("rates").c_str(), s.inputs.samples_per_env,
              s.inputs.costs_binary ? "" : "; two statements, each with half of each delta");
  const auto value = [&](const Guarantees& g) { return success ? g.guaranteed_success() : g.cost_bound(); };
  if (now) std::printf("  at its own N = %lld: %s %.4f\n", *s.current_n, success ? "guaranteed success" : "cost bound", value(*now));
  if (a.reachable) {
    std::printf("  N = %lld training environments reach it: %s %.6f", a.n_envs, success ? "guaranteed success" : "cost bound", value(a.at));
    if (a.n_envs > 1) std::printf(" (N = %lld gives %.6f)", a.n_envs - 1, value(GuaranteesAt(s.inputs, a.n_envs - 1)));
    std::printf("\n");
  } else if (a.beyond_limit) {
    std::printf("  no N reaches it: with %s %.4f the bound tends to %.4f as N grows and never passes it (at N = %lld: %.4f)\n",
                success ? "a failure rate of" : "a mean cost of", success ? s.inputs.emp_failure : s.inputs.emp_cost, a.limit, a.n_envs,
                value(a.at));
  } else {
    std::printf("  not within N <= %lld (--max-n): there %.4f; the bound tends to %.4f as N grows\n", a.n_envs, value(a.at), a.limit);
  }
  if (a.reachable) {
    std::printf("  rollouts at N = %lld: %d NES epochs x 2N = %lld, final bound N m = %lld: %lld in all (the test environments not counted)\n", a.n_envs,
                s.epochs, static_cast<long long>(s.epochs) * 2 * a.n_envs, a.n_envs * s.inputs.samples_per_env, rollouts);
    if (s.rate) {
      std::printf("  time at %.1f rollouts per second (%s)%s: %s (prior training and the test not counted)\n", *s.rate, s.sources.at("rate").c_str(),
                  o.ranks > 1 ? (" on " + std::to_string(o.ranks) + " MPI ranks, if rollouts scale with them").c_str() : "",
                  FormatDuration(seconds).c_str());
    }
  }
  std::printf("  the plan assumes the KL and the empirical rates stay as they are at the N it answers\n");
  if (!o.figure.empty()) std::printf("  figure: %s\n", o.figure.c_str());
  return a.reachable ? 0 : 1;
}

}  // namespace pac
