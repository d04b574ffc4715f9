#include "core/pacbayes/certificate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "core/pacbayes/estimator.h"
#include "core/util/error.h"
#include "core/util/json_read.h"
#include "core/util/rng.h"

namespace pac {
namespace {

constexpr const char* kFormat = "pacstudio-certificate-1";

// The samples C_hat is the mean of, for an attempt's estimator: N m rollouts, or L policies.
long long BoundSamples(const BoundAttempt& a) { return ParseEstimator(a.estimator) == Estimator::kIndependent ? a.rollouts : a.samples; }

Guarantees FromCounts(const Certificate& c, const BoundAttempt& a) {
  if (a.rollouts <= 0) throw BoundError("an attempt of " + std::to_string(a.rollouts) + " rollouts");
  if (a.failures < 0 || a.failures > a.rollouts) {
    throw BoundError("an attempt counts " + std::to_string(a.failures) + " failures in " + std::to_string(a.rollouts) + " rollouts");
  }
  const double n = static_cast<double>(a.rollouts);
  return ComputeGuarantees(c.kl, static_cast<double>(a.failures) / n, a.cost_sum / n, c.costs_binary, c.n_envs, BoundSamples(a),
                           a.guarantees.delta, a.guarantees.delta_prime);
}

}  // namespace

void RolloutCounts::Add(long long index, double cost, double failure, bool costs_binary) {
  char what[160];
  if (!(cost >= 0.0 && cost <= 1.0)) {
    std::snprintf(what, sizeof what, "rollout %lld has cost %g: a cost outside [0, 1], or a rollout that did not finish, is never counted", index, cost);
    throw BoundError(what);
  }
  if (!(failure == 0.0 || failure == 1.0)) {
    std::snprintf(what, sizeof what, "rollout %lld has failure indicator %g, not 0 or 1", index, failure);
    throw BoundError(what);
  }
  if (costs_binary && cost != failure) {
    std::snprintf(what, sizeof what, "rollout %lld costs %g but its failure indicator is %g: this task's costs are 0 or 1", index, cost, failure);
    throw BoundError(what);
  }
  ++rollouts;
  failures += failure == 1.0 ? 1 : 0;
  cost_sum += cost;
}

nlohmann::json BoundAttempt::ToJson() const {
  return {{"estimator", estimator}, {"samples", samples},   {"seed", seed},         {"rollouts", rollouts},
          {"failures", failures},   {"cost_sum", cost_sum}, {"finished", finished}, {"result", guarantees.ToJson()}};
}

BoundAttempt BoundAttempt::FromJson(const nlohmann::json& j) {
  BoundAttempt a;
  a.estimator = j.at("estimator").get<std::string>();
  a.samples = IntegerAt<long long>(j, "samples");
  a.seed = IntegerAt<std::uint64_t>(j, "seed");
  a.rollouts = IntegerAt<long long>(j, "rollouts");
  a.failures = IntegerAt<long long>(j, "failures");
  a.cost_sum = j.at("cost_sum").get<double>();
  a.finished = j.at("finished").get<std::string>();
  const auto& r = j.at("result");
  Guarantees& g = a.guarantees;
  g.costs_binary = r.at("costs_binary").get<bool>();
  g.kl = r.at("kl").get<double>();
  g.n_envs = IntegerAt<long long>(r, "n_envs");
  g.samples = IntegerAt<long long>(r, "bound_samples");
  g.delta = r.at("delta").get<double>();
  g.delta_prime = r.at("delta_prime").get<double>();
  g.delta_each = r.at("split").at("delta_each").get<double>();
  g.delta_prime_each = r.at("split").at("delta_prime_each").get<double>();
  g.emp_failure = r.at("emp_failure").get<double>();
  g.emp_cost = r.at("emp_cost").get<double>();
  const auto bound = [](const nlohmann::json& b) {
    return BoundReport{b.at("R").get<double>(), b.at("maurer").get<double>(), b.at("c_bar").get<double>(), b.at("c_bound").get<double>()};
  };
  g.failure = bound(r.at("failure"));
  g.cost = bound(r.at("cost"));
  return a;
}

int Certificate::stated() const {
  int best = -1;
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    if (best < 0 || attempts[i].guarantees.guaranteed_success() < attempts[static_cast<std::size_t>(best)].guarantees.guaranteed_success()) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

double Certificate::guaranteed_success() const {
  double g = 1.0;
  for (const auto& a : attempts) g = std::min(g, a.guarantees.guaranteed_success());
  return attempts.empty() ? 0.0 : g;
}

double Certificate::cost_bound() const {
  double c = 0.0;
  for (const auto& a : attempts) c = std::max(c, a.guarantees.cost_bound());
  return attempts.empty() ? 1.0 : c;
}

double Certificate::probability_both() const {
  double p = 1.0;
  for (const auto& a : attempts) p = std::min(p, a.guarantees.probability_both());
  return attempts.empty() ? 0.0 : p;
}

nlohmann::json Certificate::ToJson() const {
  nlohmann::json att = nlohmann::json::array();
  for (const auto& a : attempts) att.push_back(a.ToJson());
  nlohmann::json j{{"format", kFormat},
                   {"software", {{"name", "pacstudio"}, {"version", software_version}}},
                   {"created", created},
                   {"task", task},
                   {"task_options", task_options},
                   {"task_options_hash", task_options_hash},
                   {"prior", {{"path", prior_path}, {"hash", prior_hash}}},
                   {"posterior", {{"path", posterior_path}, {"epoch", posterior_epoch}, {"hash", posterior_hash}}},
                   {"training_environments", {{"stream", train_stream}, {"indices", {0, n_envs}}, {"n_envs", n_envs}}},
                   {"kl", kl},
                   {"costs_binary", costs_binary},
                   {"attempts", att},
                   {"superseded", superseded}};
  // The statement, for a reader who wants only it (recomputed from the attempts on reading, never trusted).
  if (!attempts.empty()) {
    j["statement"] = {{"guaranteed_success", guaranteed_success()},
                      {"cost_bound", cost_bound()},
                      {"probability_both", probability_both()},
                      {"attempts", attempts.size()},
                      {"rule", "the most conservative over every attempt: the lowest guaranteed success, the highest cost bound, the lowest probability"}};
  }
  return j;
}

Certificate Certificate::FromJson(const nlohmann::json& j) {
  try {
    if (!j.is_object() || !j.contains("format") || j["format"] != kFormat) {
      throw BoundError("not a pacstudio certificate (format " + (j.is_object() && j.contains("format") ? j["format"].dump() : std::string("none")) + ")");
    }
    Certificate c;
    c.software_version = j.at("software").at("version").get<std::string>();
    c.created = j.at("created").get<std::string>();
    c.task = j.at("task").get<std::string>();
    c.task_options = j.at("task_options");
    c.task_options_hash = j.at("task_options_hash").get<std::string>();
    c.prior_path = j.at("prior").at("path").get<std::string>();
    c.prior_hash = j.at("prior").at("hash").get<std::string>();
    c.posterior_path = j.at("posterior").at("path").get<std::string>();
    c.posterior_epoch = IntegerAt<int>(j.at("posterior"), "epoch");
    c.posterior_hash = j.at("posterior").at("hash").get<std::string>();
    c.train_stream = IntegerAt<std::uint64_t>(j.at("training_environments"), "stream");
    c.n_envs = IntegerAt<long long>(j.at("training_environments"), "n_envs");
    c.kl = j.at("kl").get<double>();
    c.costs_binary = j.at("costs_binary").get<bool>();
    for (const auto& a : j.at("attempts")) c.attempts.push_back(BoundAttempt::FromJson(a));
    c.superseded = j.value("superseded", nlohmann::json::array());
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw BoundError(std::string("malformed certificate: ") + e.what());
  }
}

Certificate Certificate::Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("certificate " + file.string() + " cannot be read");
  try {
    nlohmann::json j;
    in >> j;
    return FromJson(j);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("certificate " + file.string() + " is not JSON (" + e.what() + ")");
  } catch (const BoundError& e) {
    throw InputError("certificate " + file.string() + ": " + e.what());
  }
}

std::string PosteriorHash(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) {
  Fnv1a h;
  const std::uint64_t dim = static_cast<std::uint64_t>(mu.size());
  h.Add(&dim, sizeof dim);
  for (Eigen::Index i = 0; i < mu.size(); ++i) h.AddDouble(mu[i]);
  for (Eigen::Index i = 0; i < log_var.size(); ++i) h.AddDouble(log_var[i]);
  return HashHex(h.value());
}

std::uint64_t DefaultBoundSeed(const std::string& posterior_hash) { return DeriveSeed(HashString(posterior_hash.c_str()), 0, HashString("bound-seed")); }

std::vector<std::string> Recompute(const Certificate& c) {
  std::vector<std::string> problems;
  const auto differs = [](double stored, double again) { return !(std::abs(stored - again) <= 1e-12 * std::max(1.0, std::abs(again))); };
  for (std::size_t i = 0; i < c.attempts.size(); ++i) {
    const BoundAttempt& a = c.attempts[i];
    const std::string name = "attempt " + std::to_string(i + 1) + " (" + a.estimator + ", " + std::to_string(a.samples) + " samples, seed " +
                             std::to_string(a.seed) + ")";
    Guarantees g;
    try {
      g = FromCounts(c, a);
    } catch (const BoundError& e) {
      problems.push_back(name + ": " + e.what());
      continue;
    }
    const Guarantees& s = a.guarantees;
    char line[256];
    const auto check = [&](const char* what, double stored, double again) {
      if (!differs(stored, again)) return;
      std::snprintf(line, sizeof line, "%s: %s is %.17g in the certificate, %.17g from its counts", name.c_str(), what, stored, again);
      problems.push_back(line);
    };
    check("the KL", s.kl, c.kl);
    check("the failure rate", s.emp_failure, g.emp_failure);
    check("the mean cost", s.emp_cost, g.emp_cost);
    check("C_bar (failure)", s.failure.c_bar, g.failure.c_bar);
    check("C_bound (failure)", s.failure.c_bound, g.failure.c_bound);
    check("C_bar (cost)", s.cost.c_bar, g.cost.c_bar);
    check("C_bound (cost)", s.cost.c_bound, g.cost.c_bound);
    check("delta per statement", s.delta_each, g.delta_each);
    check("delta' per statement", s.delta_prime_each, g.delta_prime_each);
    if (s.samples != g.samples) problems.push_back(name + ": it counts " + std::to_string(s.samples) + " samples, its estimator " + std::to_string(g.samples));
    if (s.n_envs != c.n_envs) problems.push_back(name + ": N = " + std::to_string(s.n_envs) + ", the certificate's " + std::to_string(c.n_envs));
    if (s.costs_binary != c.costs_binary) problems.push_back(name + ": it was made as if the costs were " + (s.costs_binary ? "" : "not ") + "0 or 1");
  }
  return problems;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

}  // namespace pac
