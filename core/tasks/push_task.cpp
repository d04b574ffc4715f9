#include "core/tasks/push_task.h"

#include <cmath>
#include <deque>
#include <numbers>

#include "core/robot/arm_controller.h"
#include "core/sim/world.h"
#include "core/util/assets.h"
#include "core/util/error.h"
#include "core/tasks/operator.h"
#include "core/tasks/tabletop_setup.h"
#include "core/util/rng.h"

namespace pac {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFingerZ = 0.025;        // tool point height above the table, m
constexpr double kGripperOpening = 0.03;  // the paper's (docs/TASKS.md)
constexpr double kMaxStep = 0.02;         // per action (5 Hz): at most 10 cm/s
constexpr int kStepsPerAction = 48;       // 240 Hz / 5 Hz
constexpr double kDecision_s = 0.2;       // 5 Hz
constexpr int kMaxActions = 60;           // 2880 physics steps, inside the authors' 3000
constexpr double kCostScale = 0.2;        // m of distance from the region that costs 1

Eigen::Isometry3d ToolPose(const Eigen::Vector2d& xy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(xy.x(), xy.y(), kFingerZ);
  X.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return X;
}

// Joint positions that put the tool at X_BT, by resolved-rate iterations on the model alone.
Eigen::VectorXd SolveIk(const KinematicChain& chain, Eigen::VectorXd q, const Eigen::Isometry3d& X_BT) {
  ResolvedRateConfig c;
  const Eigen::VectorXd posture = q;
  for (int i = 0; i < 400; ++i) {
    q += 0.02 * ResolvedRateVelocities(chain, q, X_BT, Eigen::Matrix<double, 6, 1>::Zero(), posture, c, 0.02);
  }
  return q;
}

class PushEnvironment : public ArmTaskEnvironment {
 public:
  PushEnvironment(EnvSpec spec, Renderer* renderer) : ArmTaskEnvironment(std::move(spec), renderer) { Reset(); }

  int action_dim() const override { return 2; }
  bool done() const override { return done_; }
  bool success() const override { return InRegion(BoxXY()); }
  double cost() const override { return std::min(1.0, DistanceToRegion(BoxXY()) / kCostScale); }

  Eigen::Vector2d BoxXY() const { return world_->BodyPose(box_body_).translation().head<2>(); }
  double BoxYaw() const {
    const Eigen::Matrix3d R = world_->BodyPose(box_body_).linear();
    return std::atan2(R(1, 0), R(0, 0));
  }
  Eigen::Vector2d box_size() const { return box_size_; }
  Eigen::Vector2d setpoint() const { return setpoint_; }
  Eigen::Vector4d region() const { return region_; }  // x0, x1, y0, y1

  void Reset() override {
    const auto& p = spec_.params;
    const auto& box = p.at("box");
    box_size_ = Eigen::Vector2d(box.at("length_m").get<double>(), box.at("width_m").get<double>());
    const double height = box.at("height_m").get<double>();
    const auto& start = p.at("start");
    const auto& r = p.at("region");
    region_ = Eigen::Vector4d(r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>(), r.at(3).get<double>());

    scene_ = TabletopTaskScene(spec_.task, 150, 90.0);  // 1.4 m of table: start, target and the way between
    // The target region: a thin static marker, flush with the table (no collision role).
    BodyDesc target;
    target.name = "target";
    target.shape = Shape::Box(region_[1] - region_[0], region_[3] - region_[2], 0.001);
    target.X_WB.translation() = Eigen::Vector3d(0.5 * (region_[0] + region_[1]), 0.5 * (region_[2] + region_[3]), -0.0004);
    target.color = Eigen::Vector3f(0.3f, 0.75f, 0.35f);
    scene_.bodies.push_back(target);
    BodyDesc b;
    b.name = "box";
    b.shape = Shape::Box(box_size_.x(), box_size_.y(), height);
    b.X_WB = Eigen::Translation3d(start.at(0).get<double>(), start.at(1).get<double>(), 0.5 * height) *
             Eigen::AngleAxisd(start.at(2).get<double>(), Eigen::Vector3d::UnitZ());
    b.mass_kg = box.at("mass_kg").get<double>();
    b.color = Eigen::Vector3f(0.85f, 0.45f, 0.15f);
    scene_.bodies.push_back(b);
    box_body_ = scene_.BodyIndex("box");

    // The arm starts with the fingers at the fixed height behind the box's start region.
    const KinematicChain chain(*PandaLikeArm(), "panda_link0", "panda_grasptarget");
    setpoint_ = Eigen::Vector2d(0.40, start.at(1).get<double>());
    const Eigen::VectorXd q = SolveIk(chain, ArmReadyPose(), ToolPose(setpoint_));
    scene_.robots.push_back(ArmAt(q, 0.5 * kGripperOpening));
    ArmController::Config config;
    config.q_posture = q;
    BuildWorld(config);
    arm_->HoldGripper(kGripperOpening);
    arm_->MoveTo(*world_, ToolPose(setpoint_), 0.0);
    history_.assign(5, setpoint_);
    actions_ = 0;
    done_ = false;
  }

  const Observation& Observe() override {
    RenderDepthObservation();
    // State: the tool's x, y now, then the last five (oldest last).
    const Eigen::Vector2d p = arm_->ToolPose(*world_).translation().head<2>();
    observation_.state.resize(12);
    observation_.state.head<2>() = p;
    for (int k = 0; k < 5; ++k) observation_.state.segment<2>(2 + 2 * k) = history_[static_cast<std::size_t>(k)];
    return observation_;
  }

  // Planar: the twist's x and y over one decision, at most the action's step.
  Eigen::VectorXd TwistAction(const Twist& twist) const override {
    const Eigen::Vector2d d = (kDecision_s * twist.linear.head<2>()).cwiseMax(-kMaxStep).cwiseMin(kMaxStep);
    if (d.norm() < 5e-4) return {};
    return d;
  }
  double decision_period_s() const override { return kDecision_s; }

  void Act(const Eigen::VectorXd& action) override {
    if (action.size() != 2) throw UsageError(spec_.task + " actions are (dx, dy)");
    if (done_) return;
    const Eigen::Vector2d d = action.head<2>().cwiseMax(-kMaxStep).cwiseMin(kMaxStep);
    // The setpoint moves; the workspace keeps it on the table in front of the robot.
    setpoint_ = (setpoint_ + d).cwiseMax(Eigen::Vector2d(0.3, -0.35)).cwiseMin(Eigen::Vector2d(0.9, 0.35));
    history_.pop_back();
    history_.push_front(arm_->ToolPose(*world_).translation().head<2>());
    arm_->MoveTo(*world_, ToolPose(setpoint_), kStepsPerAction * world_->scene().world.time_step_s);
    StepArm(kStepsPerAction);
    ++actions_;
    done_ = actions_ >= kMaxActions || success();
  }

 private:  bool InRegion(const Eigen::Vector2d& p) const {
    return p.x() >= region_[0] && p.x() <= region_[1] && p.y() >= region_[2] && p.y() <= region_[3];
  }
  double DistanceToRegion(const Eigen::Vector2d& p) const {
    const double dx = std::max({region_[0] - p.x(), 0.0, p.x() - region_[1]});
    const double dy = std::max({region_[2] - p.y(), 0.0, p.y() - region_[3]});
    return std::hypot(dx, dy);
  }

  Eigen::Vector2d box_size_, setpoint_;
  Eigen::Vector4d region_;
  std::deque<Eigen::Vector2d> history_;
  int box_body_ = 0, actions_ = 0;
  bool done_ = false;
};

// How far the box reaches from its centre behind it (along -u) and to its side (along n).
struct BoxExtent {
  double behind = 0.0, lateral = 0.0;
};
BoxExtent Extent(const Eigen::Vector2d& size, double yaw, const Eigen::Vector2d& u) {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d half = 0.5 * size, n(-u.y(), u.x());
  return {std::abs(u.dot(ax)) * half.x() + std::abs(u.dot(ay)) * half.y(), std::abs(n.dot(ax)) * half.x() + std::abs(n.dot(ay)) * half.y()};
}

// The simulated person at the push task (docs/OPERATOR.md). They look at
// the box and the tool; aim a push through the box towards the middle of the
// target with an error in the direction and in where across the face they
// put the fingers (drawn per aim); go there round the box, then push at
// their top speed, steering to stay on the line; and re-aim (new errors)
// when the fingers slip off the face.
class PushOperatorIntent : public OperatorIntent {
 public:
  Eigen::VectorXd See(const Environment& env) const override {
    const auto& e = dynamic_cast<const PushEnvironment&>(env);
    if (!known_) {
      region_ = e.region();
      size_ = e.box_size();
      known_ = true;
    }
    Eigen::VectorXd s(5);
    s << e.BoxXY(), e.BoxYaw(), e.EndEffectorPose().translation().head<2>();
    return s;
  }
  void Begin(const OperatorConfig& c, Rng& rng) override {
    known_ = false;
    pushing_ = false;
    Aim(c, rng);
  }
  Eigen::Vector3d Want(const Eigen::VectorXd& seen, const OperatorConfig& c, Rng& rng) override {
    const Eigen::Vector2d b = seen.head<2>(), p = seen.tail<2>();
    const Eigen::Vector4d& r = region_;
    const Eigen::Vector2d goal(0.5 * (r[0] + r[1]), std::clamp(b.y(), r[2] + 0.03, r[3] - 0.03));
    const Eigen::Vector2d u0 = (goal - b).normalized();
    const Eigen::Vector2d u = Eigen::Rotation2Dd(direction_error_) * u0, n(-u.y(), u.x());
    const BoxExtent ext = Extent(size_, seen[2], u);
    constexpr double kFinger = 0.012;  // the fingers' half extent around the tool point, m
    const double back = ext.behind + kFinger;
    const Eigen::Vector2d contact = b - u * back + n * std::clamp(offset_, -ext.lateral, ext.lateral);
    const double along = (p - b).dot(u), across = (p - contact).dot(n);
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    if (pushing_) {
      if (std::abs(across) > 0.6 * ext.lateral + kFinger || along > -back + 0.02) {
        Aim(c, rng);  // off the face, or beside the box: look again and aim anew
        pushing_ = false;
      } else {
        v = c.speed_limit_mps * u - 2.0 * across * n;  // on: push, steering back onto the line
      }
    }
    if (!pushing_) {
      const Eigen::Vector2d stand = contact - 0.04 * u;
      Eigen::Vector2d target = stand;
      if (along > -back - 0.01) {
        // Not behind the box: round it on the nearer side, clear of it, first sideways.
        const double side = (p - b).dot(n) >= 0.0 ? 1.0 : -1.0;
        const double clear = ext.lateral + kFinger + 0.04;
        target = std::abs((p - b).dot(n)) < clear - 0.01 ? Eigen::Vector2d(p + n * side * (clear - std::abs((p - b).dot(n))) - 0.01 * u)
                                                          : Eigen::Vector2d(b + n * side * clear - u * (back + 0.04));
      }
      v = (target - p) / 0.4;  // a person closes most of a gap in about half a second
      if (target == stand && (stand - p).norm() < 0.01) pushing_ = true;
    }
    return Eigen::Vector3d(v.x(), v.y(), 0.0);
  }

 private:
  void Aim(const OperatorConfig& c, Rng& rng) {
    direction_error_ = c.aim_direction_rad * rng.Normal();
    offset_ = c.aim_offset_m * rng.Normal();
  }
  mutable bool known_ = false;
  mutable Eigen::Vector4d region_ = Eigen::Vector4d::Zero();
  mutable Eigen::Vector2d size_ = Eigen::Vector2d::Zero();
  bool pushing_ = false;
  double direction_error_ = 0.0, offset_ = 0.0;
};

}  // namespace

EnvSpec PushTask::Sample(std::uint64_t seed, std::int64_t index) const {
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(index), HashString(name().c_str())));
  EnvSpec spec;
  spec.task = name();
  spec.seed = seed;
  spec.index = index;
  spec.params["box"] = {{"length_m", rng.Uniform(0.04, 0.08)}, {"width_m", rng.Uniform(0.06, 0.10)},
                        {"height_m", rng.Uniform(0.05, 0.08)}, {"mass_kg", rng.Uniform(0.1, 0.2)}};
  if (hard_) {
    spec.params["start"] = {rng.Uniform(0.50, 0.65), rng.Uniform(-0.15, 0.15), rng.Uniform(-kPi / 4, kPi / 4)};
    spec.params["region"] = {0.75, 0.80, -0.15, 0.15};
  } else {
    spec.params["start"] = {rng.Uniform(0.55, 0.65), rng.Uniform(-0.10, 0.10), rng.Uniform(-kPi / 4, kPi / 4)};
    spec.params["region"] = {0.75, 0.80, -0.12, 0.12};
  }
  return spec;
}

std::unique_ptr<Environment> PushTask::Make(const EnvSpec& spec, Renderer* renderer) const {
  return std::make_unique<PushEnvironment>(spec, renderer);
}

Eigen::VectorXd PushTask::ExpertAction(Environment& env, int demo) const {
  auto& e = dynamic_cast<PushEnvironment&>(env);
  const Eigen::Vector2d b = e.BoxXY();
  const Eigen::Vector4d reg = e.region();
  // Aim at the middle of the region's depth, at the box's own y where the region allows.
  const Eigen::Vector2d goal(0.5 * (reg[0] + reg[1]), std::clamp(b.y(), reg[2] + 0.03, reg[3] - 0.03));
  const Eigen::Vector2d u = (goal - b).normalized();
  const Eigen::Vector2d n(-u.y(), u.x());
  // How far the box extends behind its centre along -u, and to its side.
  const BoxExtent ext = Extent(e.box_size(), e.BoxYaw(), u);
  const double behind = ext.behind, lateral_extent = ext.lateral;
  // Demo 0 pushes at the centre of the face; demo 1 near a corner (towards the goal's side, else +n).
  const double side = (goal - b).dot(n) >= 0 ? 1.0 : -1.0;
  const double offset = demo % 2 == 0 ? 0.0 : 0.55 * lateral_extent * side;
  const double finger = 0.012;  // fingers' half extent around the tool point, m
  const Eigen::Vector2d contact = b - u * (behind + finger) + n * offset;
  const Eigen::Vector2d p = e.setpoint();
  const Eigen::Vector2d to_contact = contact - p;
  // Behind the box and on its line: push on towards the goal. Otherwise go round to the contact point,
  // staying clear of the box.
  const double along = (p - b).dot(u);
  const double across = std::abs((p - (b + n * offset)).dot(n));
  Eigen::Vector2d step;
  if (along < -(behind + finger) + 0.02 && across < 0.015) {
    step = 0.02 * u + 0.5 * n * (contact - p).dot(n);
  } else if (along > -(behind + finger) - 0.005 && (p - b).norm() < behind + lateral_extent + 0.05) {
    // Too close beside or ahead: back off away from the box first.
    step = 0.02 * ((p - b).normalized() - u).normalized();
  } else {
    step = to_contact - 0.02 * u;  // to a point just behind the contact
  }
  if (step.norm() > 0.02) step *= 0.02 / step.norm();
  return step;
}

nlohmann::json PushTask::prior_architecture() const {
  // The authors' two convolutions and 40 keypoints, both strided here (the
  // decoder then infers one observation in under 0.5 ms on this machine).
  return {{"latent_dim", 5},
          {"image_size", 150},
          {"state_dim", 12},
          {"action_dim", 2},
          {"net_action_dim", 2},
          {"sequence", true},
          {"window", 0},
          {"loss", "l1+3l2"},
          {"image_branches", {"1:10x5/2,20x3/2"}},
          {"decoder_hidden", {80, 80, 80}}};
}

Viewpoint PushTask::SamplesView(const EnvSpec& /*spec*/) const {
  return {Eigen::Vector3d(0.64, -0.30, 0.80), Eigen::Vector3d(0.66, 0.0, 0.0), 45.0 * std::numbers::pi / 180.0};
}

ScaleBar PushTask::SamplesScaleBar(const EnvSpec& /*spec*/) const { return {Eigen::Vector3d(0.55, -0.18, 0.0), 0.1, "10 cm on the table"}; }

Viewpoint PushTask::VideoView() const { return TabletopVideoView(); }

std::unique_ptr<OperatorIntent> PushTask::MakeOperatorIntent() const { return std::make_unique<PushOperatorIntent>(); }

}  // namespace pac
