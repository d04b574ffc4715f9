#include "core/pacbayes/nes.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>

#include "core/pacbayes/bounds.h"
#include "core/util/atomic_file.h"
#include "core/util/json_read.h"
#include "core/util/rng.h"

namespace pac {
namespace {

constexpr const char* kFormat = "pacstudio-posterior-1";
constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kAdamEps = 1e-8;  // Adam's defaults

std::vector<double> ToVec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
Eigen::VectorXd FromVec(const nlohmann::json& j) {
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

nlohmann::json StatsToJson(const NesEpochStats& e) {
  return {{"epoch", e.epoch}, {"empirical_cost", e.empirical_cost}, {"kl", e.kl}, {"R", e.R}, {"maurer", e.maurer},
          {"bound_estimate", e.bound_estimate()}, {"lr_mu", e.lr_mu}, {"lr_log_var", e.lr_log_var},
          {"seconds", e.seconds}, {"mu", ToVec(e.mu)}, {"log_var", ToVec(e.log_var)}};
}
NesEpochStats StatsFromJson(const nlohmann::json& j) {
  NesEpochStats e;
  e.epoch = IntegerAt<int>(j, "epoch");
  e.empirical_cost = j.at("empirical_cost").get<double>();
  e.kl = j.at("kl").get<double>();
  e.R = j.at("R").get<double>();
  e.maurer = j.at("maurer").get<double>();
  e.lr_mu = j.at("lr_mu").get<double>();
  e.lr_log_var = j.at("lr_log_var").get<double>();
  e.seconds = j.at("seconds").get<double>();
  e.mu = FromVec(j.at("mu"));
  e.log_var = FromVec(j.at("log_var"));
  return e;
}

// The epoch's eps, one row per training environment: a function of (seed, epoch) alone.
Eigen::MatrixXd EpochNoise(const NesConfig& c, int epoch, int dim) {
  Rng rng(DeriveSeed(c.seed, static_cast<std::uint64_t>(epoch), HashString("nes-epoch")));
  Eigen::MatrixXd eps(c.n_envs, dim);
  for (Eigen::Index i = 0; i < eps.rows(); ++i) {
    for (Eigen::Index k = 0; k < dim; ++k) eps(i, k) = rng.Normal();
  }
  return eps;
}

void AdamStep(Eigen::VectorXd& x, Eigen::VectorXd& m, Eigen::VectorXd& v, const Eigen::VectorXd& g, double lr, int t) {
  m = kBeta1 * m + (1.0 - kBeta1) * g;
  v = kBeta2 * v + (1.0 - kBeta2) * g.cwiseProduct(g);
  const double c1 = 1.0 - std::pow(kBeta1, t), c2 = 1.0 - std::pow(kBeta2, t);
  x.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + kAdamEps);
}

// Whether a folder's metadata and a command's are the same run. Where both
// name the prior by its hash, the hash identifies it and its path may differ
// (the folder and its prior were copied or moved together); otherwise every
// key must match.
bool SameRun(nlohmann::json saved, nlohmann::json given) {
  saved = WithHexPriorHash(std::move(saved));
  given = WithHexPriorHash(std::move(given));
  if (saved.is_object() && given.is_object() && saved.contains("prior_hash") && given.contains("prior_hash")) {
    saved.erase("prior");
    given.erase("prior");
  }
  return saved == given;
}

}  // namespace

nlohmann::json WithHexPriorHash(nlohmann::json metadata) {
  if (metadata.is_object() && metadata.contains("prior_hash") && metadata.at("prior_hash").is_number_integer()) {
    metadata["prior_hash"] = HashHex(metadata.at("prior_hash").get<std::uint64_t>());
  }
  return metadata;
}

nlohmann::json NesConfig::ToJson() const {
  return {{"n_envs", n_envs}, {"epochs", epochs}, {"lr_mu", lr_mu}, {"lr_log_var", lr_log_var}, {"delta", delta},
          {"fitness_shaping", fitness_shaping}, {"seed", seed}};
}

NesConfig NesConfig::FromJson(const nlohmann::json& j) {
  NesConfig c;
  c.n_envs = IntegerAt<long long>(j, "n_envs");
  c.epochs = IntegerAt<int>(j, "epochs");
  c.lr_mu = j.at("lr_mu").get<double>();
  c.lr_log_var = j.at("lr_log_var").get<double>();
  c.delta = j.at("delta").get<double>();
  c.fitness_shaping = j.at("fitness_shaping").get<bool>();
  c.seed = IntegerAt<std::uint64_t>(j, "seed");
  return c;
}

NesTrainer::NesTrainer(int dim, const NesConfig& config, const std::filesystem::path& out_dir, nlohmann::json metadata)
    : config_(config), out_(out_dir), metadata_(std::move(metadata)), dim_(dim) {
  if (dim <= 0) throw UsageError("the latent needs at least one dimension");
  if (config.n_envs <= 0) throw UsageError("N = " + std::to_string(config.n_envs) + ": fine-tuning needs at least one training environment");
  if (config.epochs <= 0) throw UsageError("epochs = " + std::to_string(config.epochs) + " must be at least 1");
  if (!(config.delta > 0.0 && config.delta < 1.0)) throw UsageError("delta = " + std::to_string(config.delta) + " is not in (0, 1)");
  mu_ = Eigen::VectorXd::Zero(dim);  // the prior N(0, I)
  log_var_ = Eigen::VectorXd::Zero(dim);
  m_mu_ = v_mu_ = m_lv_ = v_lv_ = Eigen::VectorXd::Zero(dim);
  const auto file = out_ / "posterior.json";
  if (!std::filesystem::exists(file)) return;
  const nlohmann::json j = Read(out_);
  const NesConfig saved = NesConfig::FromJson(j.at("config"));
  // Everything but the epoch count must match: the run continues, it does not change course.
  nlohmann::json a = saved.ToJson(), b = config.ToJson();
  a.erase("epochs");
  b.erase("epochs");
  if (a != b) throw UsageError("posterior " + file.string() + " was trained with other settings (" + saved.ToJson().dump() + "): use another folder");
  if (!metadata_.is_null() && !SameRun(j.at("metadata"), metadata_)) {
    throw UsageError("posterior " + file.string() + " belongs to another prior or task (" + j.at("metadata").dump() + ")");
  }
  // A moved folder's prior has another path but the same hash: the run goes on, naming the prior where it is now.
  const nlohmann::json given = metadata_;
  metadata_ = WithHexPriorHash(j.at("metadata"));
  if (given.is_object() && given.contains("prior")) metadata_["prior"] = given.at("prior");
  if (static_cast<int>(j.at("mu").size()) != dim) throw NesError("posterior " + file.string() + " has another latent dimension");
  epoch_ = IntegerAt<int>(j, "epoch");
  best_ = IntegerAt<int>(j, "best_epoch");
  mu_ = FromVec(j.at("mu"));
  log_var_ = FromVec(j.at("log_var"));
  m_mu_ = FromVec(j.at("adam").at("m_mu"));
  v_mu_ = FromVec(j.at("adam").at("v_mu"));
  m_lv_ = FromVec(j.at("adam").at("m_log_var"));
  v_lv_ = FromVec(j.at("adam").at("v_log_var"));
  history_ = History(j);
}

std::vector<NesEpochStats> NesTrainer::History(const nlohmann::json& j) {
  std::vector<NesEpochStats> h;
  for (const auto& e : j.at("history")) h.push_back(StatsFromJson(e));
  return h;
}

nlohmann::json NesTrainer::Read(const std::filesystem::path& out_dir) {
  const auto file = out_dir / "posterior.json";
  std::ifstream in(file);
  if (!in) throw NesError("posterior " + file.string() + ": cannot be read (train one with 'pacstudio train-posterior')");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw NesError("posterior " + file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat) throw NesError("posterior " + file.string() + " is not a pacstudio posterior");
  // Every field a reader of the file takes, checked here once, so that a
  // damaged or hand-edited file is refused naming itself, never half-read.
  const auto bad = [&](const std::string& what) { return NesError("posterior " + file.string() + ": " + what); };
  try {
    (void)NesConfig::FromJson(j.at("config"));
    (void)j.at("metadata");
    const auto vector = [&](const nlohmann::json& v, const std::string& name, Eigen::Index dim) {
      const Eigen::VectorXd x = FromVec(v);
      if (x.size() == 0 || x.size() > 1'000'000) throw bad(name + " has " + std::to_string(x.size()) + " dimensions");
      if (dim >= 0 && x.size() != dim) throw bad(name + " has " + std::to_string(x.size()) + " dimensions, not " + std::to_string(dim));
      if (!x.allFinite()) throw bad(name + " holds a number that is not finite");
    };
    const Eigen::Index dim = static_cast<Eigen::Index>(j.at("mu").size());
    vector(j.at("mu"), "mu", -1);
    vector(j.at("log_var"), "log_var", dim);
    for (const char* k : {"m_mu", "v_mu", "m_log_var", "v_log_var"}) vector(j.at("adam").at(k), std::string("adam.") + k, dim);
    const auto history = History(j);
    for (const auto& e : history) {
      if (e.mu.size() != dim || e.log_var.size() != dim) throw bad("epoch " + std::to_string(e.epoch) + " of its history has another dimension");
    }
    const int epoch = IntegerAt<int>(j, "epoch"), best = IntegerAt<int>(j, "best_epoch");
    if (epoch < 0 || static_cast<std::size_t>(epoch) != history.size()) {
      throw bad("epoch " + std::to_string(epoch) + " but " + std::to_string(history.size()) + " epochs in its history");
    }
    if (best < 0 || best > epoch) throw bad("best_epoch " + std::to_string(best) + " is not one of its " + std::to_string(epoch) + " epochs");
    if (best > 0) {
      vector(j.at("best").at("mu"), "best.mu", dim);
      vector(j.at("best").at("log_var"), "best.log_var", dim);
    }
  } catch (const nlohmann::json::exception& e) {
    throw bad(std::string("malformed (") + e.what() + ")");
  }
  return j;
}

std::vector<CostQuery> NesTrainer::EpochQueries() const {
  const Eigen::MatrixXd eps = EpochNoise(config_, epoch_ + 1, dim_);
  const Eigen::VectorXd sigma = (0.5 * log_var_.array()).exp();
  std::vector<CostQuery> q;
  q.reserve(static_cast<std::size_t>(2 * config_.n_envs));
  for (long long i = 0; i < config_.n_envs; ++i) {
    const Eigen::VectorXd d = sigma.cwiseProduct(eps.row(static_cast<Eigen::Index>(i)).transpose());
    q.push_back({i, mu_ + d});
    q.push_back({i, mu_ - d});  // antithetic
  }
  return q;
}

bool NesTrainer::RunEpoch(const CostFunction& cost, const std::atomic<bool>* cancel) {
  if (done()) return true;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<CostQuery> queries = EpochQueries();
  const std::vector<double> costs = cost(queries, cancel);
  if (cancel != nullptr && cancel->load()) return false;
  if (costs.size() != queries.size()) throw InternalError("the cost function answered " + std::to_string(costs.size()) + " of " + std::to_string(queries.size()) + " rollouts");
  const Eigen::MatrixXd eps = EpochNoise(config_, epoch_ + 1, dim_);
  const Eigen::VectorXd sigma = (0.5 * log_var_.array()).exp();
  const auto n = static_cast<Eigen::Index>(queries.size());
  const double N = static_cast<double>(config_.n_envs);

  NesEpochStats s;
  s.epoch = epoch_ + 1;
  for (const double c : costs) {
    if (!(c >= 0.0 && c <= 1.0)) throw InternalError("a rollout cost " + std::to_string(c) + ", outside [0, 1]");
  }
  s.empirical_cost = std::accumulate(costs.begin(), costs.end(), 0.0) / static_cast<double>(n);
  s.kl = GaussianKlToStandard(mu_, log_var_);
  s.R = PacR(s.kl, config_.n_envs, config_.delta);
  s.maurer = s.empirical_cost + std::sqrt(s.R);
  s.lr_mu = config_.lr_mu;
  s.lr_log_var = config_.lr_log_var;
  s.mu = mu_;
  s.log_var = log_var_;

  // The per-sample ES cost: the rollout's cost plus the score-function term of
  // sqrt(R), log(N_psi(z) / N_0(z)) / (4 N sqrt(R)) (docs/PACBAYES.md, the chain rule).
  Eigen::MatrixXd e(n, dim_);  // each sample's eps (the antithetic one's is -eps)
  Eigen::VectorXd c(n);
  for (Eigen::Index s_i = 0; s_i < n; ++s_i) {
    const Eigen::VectorXd ep = (s_i % 2 == 0 ? 1.0 : -1.0) * eps.row(s_i / 2).transpose();
    e.row(s_i) = ep.transpose();
    const Eigen::VectorXd& z = queries[static_cast<std::size_t>(s_i)].z;
    const double log_ratio = (-0.5 * log_var_.array() - 0.5 * ep.array().square() + 0.5 * z.array().square()).sum();
    c[s_i] = costs[static_cast<std::size_t>(s_i)] + log_ratio / (4.0 * N * std::sqrt(s.R));
  }
  if (config_.fitness_shaping) {
    // Rank-based utilities (lowest cost first): u_i = max(0, ln(n/2 + 1) - ln i), normalised, minus 1/n; the cost is -u.
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return c[a] < c[b]; });
    Eigen::VectorXd u(n);
    double total = 0.0;
    for (Eigen::Index r = 0; r < n; ++r) {
      u[r] = std::max(0.0, std::log(static_cast<double>(n) / 2.0 + 1.0) - std::log(static_cast<double>(r + 1)));
      total += u[r];
    }
    for (Eigen::Index r = 0; r < n; ++r) c[order[static_cast<std::size_t>(r)]] = -(u[r] / total - 1.0 / static_cast<double>(n));
  } else {
    c.array() -= c.mean();  // mean-centred
  }
  // grad_mu = E[eps c] / sigma; grad_sigma = E[(eps^2 - 1) c] / sigma; grad_logvar = 0.5 sigma grad_sigma.
  const Eigen::VectorXd grad_mu = (e.transpose() * c / static_cast<double>(n)).cwiseQuotient(sigma);
  const Eigen::VectorXd grad_sigma = ((e.array().square() - 1.0).matrix().transpose() * c / static_cast<double>(n)).cwiseQuotient(sigma);
  const Eigen::VectorXd grad_lv = 0.5 * sigma.cwiseProduct(grad_sigma);
  // Natural gradient: the inverse Fisher's diagonal, sigma^2 for mu and 2 for log sigma^2.
  const Eigen::VectorXd nat_mu = sigma.cwiseProduct(sigma).cwiseProduct(grad_mu);
  const Eigen::VectorXd nat_lv = 2.0 * grad_lv;
  const int t = epoch_ + 1;
  AdamStep(mu_, m_mu_, v_mu_, nat_mu, config_.lr_mu, t);
  AdamStep(log_var_, m_lv_, v_lv_, nat_lv, config_.lr_log_var, t);

  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  history_.push_back(s);
  if (best_ < 0 || s.bound_estimate() > history_[static_cast<std::size_t>(best_ - 1)].bound_estimate()) best_ = s.epoch;
  ++epoch_;
  if (saving_) Save();
  return true;
}

void NesTrainer::Save() const {
  std::filesystem::create_directories(out_);
  nlohmann::json h = nlohmann::json::array();
  for (const auto& e : history_) h.push_back(StatsToJson(e));
  const NesEpochStats* best = best_ > 0 ? &history_[static_cast<std::size_t>(best_ - 1)] : nullptr;
  const nlohmann::json j{{"format", kFormat},
                         {"config", config_.ToJson()},
                         {"metadata", metadata_},
                         {"epoch", epoch_},
                         {"mu", ToVec(mu_)},
                         {"log_var", ToVec(log_var_)},
                         {"adam", {{"m_mu", ToVec(m_mu_)}, {"v_mu", ToVec(v_mu_)}, {"m_log_var", ToVec(m_lv_)}, {"v_log_var", ToVec(v_lv_)}}},
                         {"best_epoch", best_},
                         {"best", best != nullptr ? nlohmann::json{{"mu", ToVec(best->mu)}, {"log_var", ToVec(best->log_var)},
                                                                   {"kl", best->kl}, {"empirical_cost", best->empirical_cost},
                                                                   {"bound_estimate", best->bound_estimate()}}
                                                  : nlohmann::json()},
                         {"history", h}};
  WriteJsonAtomically(out_ / "posterior.json", j, 1);
}

}  // namespace pac
