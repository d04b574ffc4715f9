#pragma once
// A certificate: the guarantee of one posterior and everything it rests on,
// written beside the posterior by `bound --posterior` (certificate.json).
// It names what it certifies by hash (the task's environment options, the
// prior's weights, the posterior's mu and log sigma^2 of the chosen epoch),
// which training environments and rollouts the bound counted, and every
// attempt at the bound on that posterior. A reader checks the hashes against
// the files on disk (core/learn/posterior.h: CheckCertificate) and
// recomputes every bound from the counts here (Recompute); plain data, no
// file knowledge beyond its JSON.
//
// Attempts: each distinct (estimator, samples, seed, delta, delta') that ran
// to the end is an attempt, and none is ever dropped. The statement made is
// the most conservative over them (the lowest guaranteed success, the
// highest cost bound, the lowest probability): a rerun with another seed
// can make it weaker, never stronger. It holds whenever any one attempt's
// statements hold, so at least with that attempt's probability.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/pacbayes/bounds.h"

namespace pac {

struct BoundAttempt {
  std::string estimator;            // "independent" or "paper" (core/pacbayes/estimator.h)
  long long samples = 0;            // m rollouts per environment, or L policies
  std::uint64_t seed = 0;           // the attempt's latents
  long long rollouts = 0;           // all of them, N m or N L
  long long failures = 0;           // rollouts that did not succeed
  double cost_sum = 0.0;            // the sum of their costs
  std::string finished;             // UTC, ISO 8601
  Guarantees guarantees;            // from the counts above
  nlohmann::json ToJson() const;
  static BoundAttempt FromJson(const nlohmann::json& j);  // throws nlohmann's errors on a malformed one
};

// The counts a bound is computed from, added to one rollout at a time. A
// cost outside [0, 1] or not a number (a rollout that never finished reads
// as NaN), a failure indicator that is not 0 or 1, or, for a task with 0/1
// costs, a cost that is not its failure indicator, is refused with a
// BoundError naming the rollout: nothing is ever counted in its place.
struct RolloutCounts {
  long long rollouts = 0, failures = 0;
  double cost_sum = 0.0;
  void Add(long long index, double cost, double failure, bool costs_binary);
};

struct Certificate {
  std::string task;
  nlohmann::json task_options;          // TaskOptionsJson of the rollouts' environments
  std::string task_options_hash;        // HashHex(TaskOptionsHash(...))
  std::string prior_path, prior_hash;   // the prior's folder; HashHex of its prior.pt
  std::string posterior_path;           // the posterior's folder
  int posterior_epoch = 0;              // the chosen (best) epoch, 1-based
  std::string posterior_hash;           // PosteriorHash(mu, log sigma^2) of that epoch
  long long n_envs = 0;                 // N: training environments 0..N-1 of train_stream
  std::uint64_t train_stream = 0;
  double kl = 0.0;                      // KL(P || P0) of that epoch
  bool costs_binary = true;             // Task::cost_is_failure
  std::string software_version;         // SoftwareVersion() of the writer
  std::string created;                  // UTC, ISO 8601: the first attempt's
  std::vector<BoundAttempt> attempts;   // in the order they finished
  // Earlier certificates of this folder whose posterior has changed since
  // (another epoch, more epochs): kept, not certifying anything now.
  nlohmann::json superseded = nlohmann::json::array();

  // The index of the attempt whose statement is made: the lowest guaranteed
  // success (ties: the first); -1 when there is none.
  int stated() const;
  // The statement: the lowest guaranteed success, the highest cost bound and
  // the lowest probability of any attempt.
  double guaranteed_success() const;
  double cost_bound() const;
  double probability_both() const;

  nlohmann::json ToJson() const;
  static Certificate FromJson(const nlohmann::json& j);  // throws BoundError naming what is missing or malformed
  // A certificate.json; throws BoundError naming the file and what is wrong with it.
  static Certificate Read(const std::filesystem::path& file);
};

// The hash of a posterior: FNV-1a over its dimension and the IEEE bytes of mu, then log sigma^2.
std::string PosteriorHash(const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var);

// The bound's default seed for a posterior: derived from its hash, so two
// posteriors never share one stream of latents.
std::uint64_t DefaultBoundSeed(const std::string& posterior_hash);

// The bounds recomputed from each attempt's counts (with its estimator's
// sample count): empty when every stored number is what the counts give,
// else one line per difference.
std::vector<std::string> Recompute(const Certificate& c);

// The time now as UTC ISO 8601 ("2026-12-16T17:20:00Z").
std::string UtcNow();

}  // namespace pac
