#pragma once
// Prior against posterior on the same test environments, paired: eval rolls
// both out in environment i with the same eps (the prior's z is eps, the
// posterior's mu + sigma eps), so the question "does fine-tuning help?" is
// answered by the environments where the two disagree, not by two success
// rates with their separate noise. McNemar's exact test on the discordant
// pairs says how likely a difference this large would be if fine-tuning
// changed nothing.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pac {

struct PairedComparison {
  long long n = 0;               // test environments
  long long both = 0;            // both succeed
  long long prior_only = 0;      // the prior succeeds, the posterior fails (b)
  long long posterior_only = 0;  // the posterior succeeds, the prior fails (c)
  long long neither = 0;
  // posterior success - prior success = (c - b) / n
  double difference() const;
  // Its standard error from the paired outcomes: sqrt(((b + c)/n - d^2) / n).
  double difference_se() const;
  // McNemar's exact two-sided p-value: min(1, 2 P[X <= min(b, c)]), X ~ Bin(b + c, 1/2); 1 when b + c = 0.
  double mcnemar_p() const;
};

// Counts the four kinds of pair; throws std::invalid_argument (naming both
// sizes) when the two lists are of different lengths.
PairedComparison ComparePaired(const std::vector<bool>& prior_success, const std::vector<bool>& posterior_success);

// results.json's "paired": the four counts and the derived difference,
// standard error and p-value; and back (the counts; throws nlohmann's
// exception where one is missing).
nlohmann::json PairedToJson(const PairedComparison& r);
PairedComparison PairedFromJson(const nlohmann::json& j);

// One sentence for results.md and the report, e.g. "Paired on the same 500
// test environments: the posterior succeeds where the prior fails in 20, the
// reverse in 14; difference +0.012 (standard error 0.012), McNemar's exact
// two-sided p = 0.39."
std::string PairedSentence(const PairedComparison& r);

// P[X <= k] + P[X >= n - k] for X ~ Bin(n, 1/2), k <= n/2, capped at 1: the
// exact two-sided binomial test at p = 1/2.
double McNemarExactP(long long b, long long c);

}  // namespace pac
