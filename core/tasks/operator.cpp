#include "core/tasks/operator.h"

#include <cmath>
#include <deque>
#include <fstream>
#include <set>

#include "core/sim/world.h"
#include "core/util/error.h"

namespace pac {
namespace {

struct Field {
  const char* key;
  double OperatorConfig::*member;
  double lo, hi;
};

// Every number of the configuration, with the range a person can have.
const Field kFields[] = {
    {"device_rate_hz", &OperatorConfig::device_rate_hz, 10.0, 1000.0},
    {"reaction_delay_s", &OperatorConfig::reaction_delay_s, 0.0, 2.0},
    {"speed_limit_mps", &OperatorConfig::speed_limit_mps, 0.005, 1.0},
    {"response_hz", &OperatorConfig::response_hz, 0.1, 20.0},
    {"damping", &OperatorConfig::damping, 0.05, 5.0},
    {"tremor_mps", &OperatorConfig::tremor_mps, 0.0, 0.2},
    {"tremor_correlation_s", &OperatorConfig::tremor_correlation_s, 0.005, 5.0},
    {"aim_offset_m", &OperatorConfig::aim_offset_m, 0.0, 0.1},
    {"aim_direction_rad", &OperatorConfig::aim_direction_rad, 0.0, 1.0},
    {"hesitation_rate_hz", &OperatorConfig::hesitation_rate_hz, 0.0, 5.0},
    {"hesitation_min_s", &OperatorConfig::hesitation_min_s, 0.0, 30.0},
    {"hesitation_max_s", &OperatorConfig::hesitation_max_s, 0.0, 30.0},
    {"attempt_pause_s", &OperatorConfig::attempt_pause_s, 0.0, 600.0},
    {"attempt_limit_s", &OperatorConfig::attempt_limit_s, 1.0, 3600.0},
};

// The person's hand between intent and device: the intent seen through the
// reaction delay, a pause now and then, the speed limit, a second-order
// response (overshoot below critical damping), and tremor on top.
class Hand {
 public:
  Hand(const OperatorConfig& c, Rng& rng) : c_(c), rng_(rng), dt_(1.0 / c.device_rate_hz) {}

  // One device tick at the person's time t: returns the command (m/s).
  Eigen::Vector3d Tick(double t, const Eigen::VectorXd& seen_now, OperatorIntent& intent) {
    seen_.push_back({t, seen_now});
    while (seen_.size() > 1 && seen_[1].first <= t - c_.reaction_delay_s) seen_.pop_front();
    Eigen::Vector3d want = intent.Want(seen_.front().second, c_, rng_);
    if (t < paused_until_) {
      want.setZero();
    } else if (rng_.Uniform() < c_.hesitation_rate_hz * dt_) {
      paused_until_ = t + rng_.Uniform(c_.hesitation_min_s, std::max(c_.hesitation_min_s, c_.hesitation_max_s));
      want.setZero();
    }
    if (want.norm() > c_.speed_limit_mps) want *= c_.speed_limit_mps / want.norm();
    // v'' = w^2 (want - v) - 2 zeta w v', semi-implicit Euler at the device's rate.
    const double w = 2.0 * M_PI * c_.response_hz;
    accel_ += dt_ * (w * w * (want - velocity_) - 2.0 * c_.damping * w * accel_);
    velocity_ += dt_ * accel_;
    // Tremor: an Ornstein-Uhlenbeck process with the given s.d. and correlation time.
    const double a = std::exp(-dt_ / c_.tremor_correlation_s);
    for (int k = 0; k < 3; ++k) tremor_[k] = a * tremor_[k] + c_.tremor_mps * std::sqrt(1.0 - a * a) * rng_.Normal();
    return velocity_ + tremor_;
  }

 private:
  const OperatorConfig& c_;
  Rng& rng_;
  double dt_;
  std::deque<std::pair<double, Eigen::VectorXd>> seen_;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero(), accel_ = Eigen::Vector3d::Zero(), tremor_ = Eigen::Vector3d::Zero();
  double paused_until_ = -1.0;
};

struct Attempt {
  HandEpisode episode;
  double seconds = 0.0;
  std::int64_t ticks = 0;
};

Attempt RunAttempt(const Task& task, const EnvSpec& spec, const OperatorConfig& c, OperatorIntent& intent, Rng& rng) {
  auto env = task.Make(spec, nullptr);
  intent.Begin(c, rng);
  Hand hand(c, rng);
  Attempt a;
  a.episode.spec = spec;
  const double tick_s = 1.0 / c.device_rate_hz;
  const double step_s = env->scene().world.time_step_s;
  Eigen::Vector3d command = Eigen::Vector3d::Zero();
  double t = 0.0, since_tick = 0.0;
  const auto tick = [&] {
    command = hand.Tick(t, intent.See(*env), intent);
    t += tick_s;
    ++a.ticks;
  };
  // While a decision runs, the person keeps watching and moving the device.
  env->SetStepObserver([&] {
    since_tick += step_s;
    while (since_tick >= tick_s - 1e-12) {
      since_tick -= tick_s;
      tick();
    }
  });
  tick();
  while (!env->done() && t < c.attempt_limit_s) {
    // The runner's rule: when a decision is due, the latest twist decides it;
    // one too small to move is no decision (the device is read again).
    Twist twist;
    twist.linear = command;
    const Eigen::VectorXd action = env->TwistAction(twist);
    if (action.size() == 0) {
      tick();
      continue;
    }
    const Eigen::VectorXf stored = action.cast<float>();  // what a dataset stores is what is done
    env->Act(stored.cast<double>());
    a.episode.actions.push_back(stored);
  }
  env->SetStepObserver(nullptr);
  a.episode.success = env->done() && env->success();
  a.episode.cost = env->cost();
  a.seconds = t;
  return a;
}

}  // namespace

OperatorConfig OperatorConfig::FromJson(const nlohmann::json& j, const std::string& name) {
  if (!j.is_object()) throw InputError("operator config " + name + ": expected a JSON object");
  OperatorConfig c;
  std::set<std::string> known{"max_attempts"};
  for (const auto& f : kFields) known.insert(f.key);
  for (const auto& [key, value] : j.items()) {
    if (known.count(key) == 0) throw InputError("operator config " + name + ": unknown key '" + key + "' (docs/OPERATOR.md lists them)");
  }
  for (const auto& f : kFields) {
    if (!j.contains(f.key)) continue;
    if (!j[f.key].is_number()) throw InputError("operator config " + name + ": '" + f.key + "' must be a number");
    const double v = j[f.key].get<double>();
    if (!(v >= f.lo && v <= f.hi)) {
      throw InputError("operator config " + name + ": '" + f.key + "' must be in [" + nlohmann::json(f.lo).dump() + ", " +
                       nlohmann::json(f.hi).dump() + "]");
    }
    c.*(f.member) = v;
  }
  if (j.contains("max_attempts")) {
    if (!j["max_attempts"].is_number_integer() || j["max_attempts"].get<std::int64_t>() < 1 || j["max_attempts"].get<std::int64_t>() > 100) {
      throw InputError("operator config " + name + ": 'max_attempts' must be an integer in [1, 100]");
    }
    c.max_attempts = j["max_attempts"].get<int>();
  }
  if (c.hesitation_max_s < c.hesitation_min_s) {
    throw InputError("operator config " + name + ": 'hesitation_max_s' is below 'hesitation_min_s'");
  }
  return c;
}

OperatorConfig OperatorConfig::Load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("operator config " + file.string() + ": cannot be read");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError("operator config " + file.string() + ": not JSON (" + e.what() + ")");
  }
  return FromJson(j, file.string());
}

nlohmann::json OperatorConfig::ToJson() const {
  nlohmann::json j;
  for (const auto& f : kFields) j[f.key] = this->*(f.member);
  j["max_attempts"] = max_attempts;
  return j;
}

nlohmann::json OperatorDemo::Info() const {
  return {{"attempts", attempts}, {"seconds", seconds}, {"ticks", ticks}};
}

OperatorDemo RunOperatorDemo(const Task& task, const EnvSpec& spec, const OperatorConfig& config, std::uint64_t seed,
                             int repeat) {
  std::unique_ptr<OperatorIntent> intent = task.MakeOperatorIntent();
  if (!intent) throw UsageError("the " + task.name() + " task has no operator model (docs/OPERATOR.md says which tasks have one)");
  Rng rng(DeriveSeed(DeriveSeed(seed, static_cast<std::uint64_t>(repeat), HashString("operator")), static_cast<std::uint64_t>(spec.index),
                     spec.seed));
  OperatorDemo d;
  for (int k = 0; k < config.max_attempts; ++k) {
    Attempt a = RunAttempt(task, spec, config, *intent, rng);
    d.attempts = k + 1;
    d.seconds += a.seconds + (k > 0 ? config.attempt_pause_s : 0.0);
    d.ticks += a.ticks;
    d.episode = std::move(a.episode);
    if (d.episode.success) break;
  }
  d.success = d.episode.success;
  // Every demo, kept or not, is followed by the person's pause before the next.
  d.seconds += config.attempt_pause_s;
  return d;
}

}  // namespace pac
