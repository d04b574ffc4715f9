#include "core/pacbayes/paired.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pac {

double PairedComparison::difference() const {
  return n == 0 ? 0.0 : static_cast<double>(posterior_only - prior_only) / static_cast<double>(n);
}

double PairedComparison::difference_se() const {
  if (n == 0) return 0.0;
  const double nn = static_cast<double>(n), d = difference();
  const double discordant = static_cast<double>(prior_only + posterior_only) / nn;
  return std::sqrt(std::max(0.0, discordant - d * d) / nn);
}

double PairedComparison::mcnemar_p() const { return McNemarExactP(prior_only, posterior_only); }

double McNemarExactP(long long b, long long c) {
  if (b < 0 || c < 0) throw std::invalid_argument("McNemarExactP: counts must be non-negative, got " + std::to_string(b) + " and " + std::to_string(c));
  const long long n = b + c, k = std::min(b, c);
  if (n == 0) return 1.0;
  // sum_{i <= k} C(n, i) 2^-n in log space: ln C(n, i) = lgamma(n + 1) - lgamma(i + 1) - lgamma(n - i + 1).
  const double nn = static_cast<double>(n), log_half_n = -nn * std::log(2.0), lg_n1 = std::lgamma(nn + 1.0);
  double tail = 0.0;
  for (long long i = 0; i <= k; ++i) {
    const double ii = static_cast<double>(i);
    tail += std::exp(lg_n1 - std::lgamma(ii + 1.0) - std::lgamma(nn - ii + 1.0) + log_half_n);
  }
  return std::min(1.0, 2.0 * tail);
}

PairedComparison ComparePaired(const std::vector<bool>& prior_success, const std::vector<bool>& posterior_success) {
  if (prior_success.size() != posterior_success.size())
    throw std::invalid_argument("ComparePaired: " + std::to_string(prior_success.size()) + " prior outcomes against " +
                                std::to_string(posterior_success.size()) + " posterior outcomes");
  PairedComparison r;
  r.n = static_cast<long long>(prior_success.size());
  for (std::size_t i = 0; i < prior_success.size(); ++i) {
    const bool a = prior_success[i], p = posterior_success[i];
    (a && p ? r.both : a ? r.prior_only : p ? r.posterior_only : r.neither) += 1;
  }
  return r;
}

nlohmann::json PairedToJson(const PairedComparison& r) {
  return {{"n", r.n},
          {"both", r.both},
          {"prior_only", r.prior_only},
          {"posterior_only", r.posterior_only},
          {"neither", r.neither},
          {"difference", r.difference()},
          {"difference_se", r.difference_se()},
          {"mcnemar_p", r.mcnemar_p()}};
}

PairedComparison PairedFromJson(const nlohmann::json& j) {
  return PairedComparison{j.at("n").get<long long>(), j.at("both").get<long long>(), j.at("prior_only").get<long long>(),
                          j.at("posterior_only").get<long long>(), j.at("neither").get<long long>()};
}

std::string PairedSentence(const PairedComparison& r) {
  char b[320];
  std::snprintf(b, sizeof b,
                "Paired on the same %lld test environments: the posterior succeeds where the prior fails in %lld, the reverse in %lld; "
                "difference %+.3f (standard error %.3f), McNemar's exact two-sided p = %.2g.",
                r.n, r.posterior_only, r.prior_only, r.difference(), r.difference_se(), r.mcnemar_p());
  return b;
}

}  // namespace pac
