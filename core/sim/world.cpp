#include "core/sim/world.h"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>

#include <algorithm>

#include "core/sim/bullet_convert.h"
#include "core/util/error.h"

namespace pac {

namespace {
// Bullet's default 4 cm margin around convex hulls would float meshes visibly
// above what they rest on; 1 mm keeps contacts stable at 240 Hz.
constexpr btScalar kHullMargin = 0.001f;
// Links without an inertial (URDF frames such as a flange or a tool point)
// get a token 1 g and 1e-6 kg m^2 so Featherstone's inertia stays regular.
constexpr double kMinMass = 1e-3;
constexpr double kMinInertia = 1e-6;
// Effort for joints whose URDF gives none (N m or N).
constexpr double kDefaultEffort = 1000.0;

btQuaternion ToBtQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()), static_cast<btScalar>(q.z()),
          static_cast<btScalar>(q.w())};
}

// The frame Bullet uses for a link (its COM, principal axes of inertia) in the
// link frame, with the principal moments and the mass.
Eigen::Isometry3d PrincipalFrame(const LinkDesc& l, Eigen::Vector3d& moments, double& mass) {
  Eigen::Isometry3d X_LF = l.X_LI;
  if (l.mass_kg <= 0.0 || l.inertia_I.isZero()) {
    mass = std::max(l.mass_kg, kMinMass);
    moments = Eigen::Vector3d::Constant(kMinInertia);
    return X_LF;
  }
  mass = l.mass_kg;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertia_I);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) *= -1.0;
  moments = es.eigenvalues().cwiseMax(kMinInertia);
  X_LF.linear() = l.X_LI.linear() * R;
  return X_LF;
}

// The motion of a joint at coordinate q, in the joint frame.
Eigen::Isometry3d JointMotion(const JointDesc& j, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (j.type == JointType::kPrismatic) {
    X.translation() = q * j.axis_J;
  } else if (j.movable()) {
    X.linear() = Eigen::AngleAxisd(q, j.axis_J).toRotationMatrix();
  }
  return X;
}
}  // namespace

struct World::RobotState {
  RobotDesc desc;
  btMultiBody* mb = nullptr;
  std::vector<Eigen::Isometry3d> X_LF;          // per URDF link: its Bullet frame in the link frame
  std::vector<int> actuated;                    // model joint index per coordinate
  std::vector<int> coordinate_links;            // Bullet link index per coordinate
  std::vector<btMultiBodyJointMotor*> motors;   // per coordinate
  std::vector<double> effort;                   // per coordinate, N m or N
};

struct World::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleIndexVertexArray>> mesh_arrays;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<std::unique_ptr<btMultiBody>> multibodies;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;

  ~Impl() {
    for (auto& c : constraints) world.removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    for (auto& m : multibodies) world.removeMultiBody(m.get());
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  btCollisionShape* MakeShape(const BodyDesc& b) { return MakeShape(b.shape, b.mass_kg == 0.0, b.name); }

  // A collision shape owned by this world; static meshes keep their triangles,
  // moving ones collide as their convex hull.
  btCollisionShape* MakeShape(const Shape& s, bool is_static, const std::string& name) {
    std::unique_ptr<btCollisionShape> shape;
    switch (s.type) {
      case ShapeType::kBox:
      {
        auto box = std::make_unique<btBoxShape>(ToBt(Eigen::Vector3d(0.5 * s.size)));
        box->initializePolyhedralFeatures();  // for face clipping against hulls
        shape = std::move(box);
        break;
      }
      case ShapeType::kSphere:
        shape = std::make_unique<btSphereShape>(static_cast<btScalar>(s.size.x()));
        break;
      case ShapeType::kCylinder:
        shape = std::make_unique<btCylinderShapeZ>(
            ToBt(Eigen::Vector3d(s.size.x(), s.size.x(), 0.5 * s.size.z())));
        break;
      case ShapeType::kCapsule:
        shape = std::make_unique<btCapsuleShapeZ>(static_cast<btScalar>(s.size.x()), static_cast<btScalar>(s.size.z()));
        break;
      case ShapeType::kPlane:
        shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
        break;
      case ShapeType::kCompound: {
        auto compound = std::make_unique<btCompoundShape>();
        for (const CompoundChild& c : *s.children) {
          compound->addChildShape(ToBt(c.X_BC), MakeShape(c.shape, /*is_static=*/false, name));
        }
        shape = std::move(compound);
        break;
      }
      case ShapeType::kMesh: {
        if (s.mesh == nullptr || s.mesh->indices.empty()) throw UsageError("body '" + name + "' has an empty mesh");
        if (is_static) {
          // Static meshes collide with their exact triangles.
          auto array = std::make_unique<btTriangleIndexVertexArray>(
              static_cast<int>(s.mesh->num_triangles()),
              reinterpret_cast<int*>(const_cast<std::uint32_t*>(s.mesh->indices.data())),
              static_cast<int>(3 * sizeof(std::uint32_t)), static_cast<int>(s.mesh->vertices.size()),
              const_cast<btScalar*>(s.mesh->vertices.front().data()), static_cast<int>(sizeof(Eigen::Vector3f)));
          shape = std::make_unique<btBvhTriangleMeshShape>(array.get(), true);
          mesh_arrays.push_back(std::move(array));
        } else {
          // Moving meshes collide with their convex hull (decomposition comes with the object importer).
          auto hull = std::make_unique<btConvexHullShape>();
          for (const auto& v : s.mesh->vertices) hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
          hull->optimizeConvexHull();
          hull->setMargin(kHullMargin);
          hull->recalcLocalAabb();
          hull->initializePolyhedralFeatures();
          shape = std::move(hull);
        }
        break;
      }
    }
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }
};

namespace {
// Two surfaces of friction coefficients a and b touch with sqrt(a b): 0.3 on
// both sides means 0.3, as a user reading the scene expects (Bullet's default
// product would make it 0.09).
btScalar GeometricMeanFriction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::sqrt(a->getFriction() * b->getFriction());
}
btScalar GeometricMeanSpinning(const btCollisionObject* a, const btCollisionObject* b) {
  return std::sqrt(a->getSpinningFriction() * b->getSpinningFriction());
}
}  // namespace

World::World(const SceneDesc& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  scene_.Validate();
  // Process-wide in Bullet; every world of ours uses the same rule.
  gCalculateCombinedFrictionCallback = &GeometricMeanFriction;
  gCalculateCombinedSpinningFrictionCallback = &GeometricMeanSpinning;
  const WorldConfig& wc = scene_.world;
  auto& w = impl_->world;
  w.setGravity(btVector3(0, 0, static_cast<btScalar>(wc.gravity_mps2)));
  w.getSolverInfo().m_numIterations = wc.solver_iterations;
  w.getSolverInfo().m_leastSquaresResidualThreshold = static_cast<btScalar>(wc.solver_residual_threshold);
  // Deterministic order of constraint solving: no randomisation.
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  // Convex pieces with polyhedral features (boxes, hulls) collide by
  // separating-axis search and face clipping: whole contact patches instead of
  // GJK's one point per step, with which thin hull walls slipped out of the
  // fingers (imported mugs: 70 of 100 held with GJK, 99 with SAT; TASKS.md).
  w.getDispatchInfo().m_enableSatConvex = true;

  for (const BodyDesc& b : scene_.bodies) {
    btCollisionShape* shape = impl_->MakeShape(b);
    const auto mass = static_cast<btScalar>(b.mass_kg);
    btVector3 inertia(0, 0, 0);
    if (mass > 0 && b.inertia_diagonal) {
      inertia = ToBt(*b.inertia_diagonal);
    } else if (mass > 0) {
      shape->calculateLocalInertia(mass, inertia);
    }
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = ToBt(b.X_WB);
    info.m_friction = static_cast<btScalar>(b.lateral_friction.value_or(wc.lateral_friction));
    info.m_spinningFriction = static_cast<btScalar>(b.spinning_friction.value_or(wc.spinning_friction));
    info.m_rollingFriction = static_cast<btScalar>(wc.rolling_friction);
    info.m_restitution = static_cast<btScalar>(wc.restitution);
    auto body = std::make_unique<btRigidBody>(info);
    if (mass > 0) body->setActivationState(DISABLE_DEACTIVATION);
    if (b.kinematic) {
      if (mass > 0) throw UsageError("body '" + b.name + "' is kinematic but has a mass");
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
      body->setActivationState(DISABLE_DEACTIVATION);
      // In the default group, so that overlap queries see the static bodies too.
      w.addRigidBody(body.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    } else {
      w.addRigidBody(body.get());
    }
    bodies_.push_back(body.get());
    impl_->bodies.push_back(std::move(body));
  }
  for (const RobotDesc& rd : scene_.robots) AddRobot(rd);
}

void World::AddRobot(const RobotDesc& rd) {
  if (rd.model == nullptr) throw UsageError("robot '" + rd.name + "' has no model");
  const RobotModel& m = *rd.model;
  const WorldConfig& wc = scene_.world;
  auto state = std::make_unique<RobotState>();
  state->desc = rd;
  const std::size_t n = m.links.size();
  std::vector<Eigen::Vector3d> moments(n);
  std::vector<double> mass(n);
  state->X_LF.resize(n);
  for (std::size_t i = 0; i < n; ++i) state->X_LF[i] = PrincipalFrame(m.links[i], moments[i], mass[i]);

  // Links: URDF link i > 0 is Bullet link i - 1; the root is the base.
  auto mb = std::make_unique<btMultiBody>(static_cast<int>(n - 1), static_cast<btScalar>(mass[0]), ToBt(moments[0]),
                                          rd.fixed_base, /*canSleep=*/false);
  mb->setBaseWorldTransform(ToBt(rd.X_WB * state->X_LF[0]));
  for (std::size_t i = 1; i < n; ++i) {
    const JointDesc& j = m.joints[static_cast<std::size_t>(m.links[i].parent_joint)];
    const auto parent = static_cast<std::size_t>(j.parent_link);
    const Eigen::Isometry3d X_FpJ = state->X_LF[parent].inverse() * j.X_PJ;  // joint in the parent's Bullet frame
    const Eigen::Isometry3d& X_CF = state->X_LF[i];                           // child Bullet frame in its link frame
    const btQuaternion rot_parent_to_this = ToBtQuat((X_FpJ.linear() * X_CF.linear()).transpose());
    const btVector3 parent_to_pivot = ToBt(Eigen::Vector3d(X_FpJ.translation()));
    const btVector3 pivot_to_com = ToBt(Eigen::Vector3d(X_CF.linear().transpose() * X_CF.translation()));
    const btVector3 axis = ToBt(Eigen::Vector3d(X_CF.linear().transpose() * j.axis_J));
    const int link = static_cast<int>(i) - 1, mb_parent = static_cast<int>(parent) - 1;
    const auto mi = static_cast<btScalar>(mass[i]);
    switch (j.type) {
      case JointType::kFixed:
        mb->setupFixed(link, mi, ToBt(moments[i]), mb_parent, rot_parent_to_this, parent_to_pivot, pivot_to_com, true);
        break;
      case JointType::kRevolute:
      case JointType::kContinuous:
        mb->setupRevolute(link, mi, ToBt(moments[i]), mb_parent, rot_parent_to_this, axis, parent_to_pivot,
                          pivot_to_com, true);
        break;
      case JointType::kPrismatic:
        mb->setupPrismatic(link, mi, ToBt(moments[i]), mb_parent, rot_parent_to_this, axis, parent_to_pivot,
                           pivot_to_com, true);
        break;
    }
  }
  mb->setHasSelfCollision(false);
  mb->finalizeMultiDof();
  auto& w = impl_->world;
  w.addMultiBody(mb.get());
  state->mb = mb.get();

  // Collision shapes: each link's collisions in one compound, in its Bullet frame.
  for (std::size_t i = 0; i < n; ++i) {
    const LinkDesc& l = m.links[i];
    if (l.collisions.empty()) continue;
    auto compound = std::make_unique<btCompoundShape>();
    for (const LinkCollision& c : l.collisions) {
      btCollisionShape* child = impl_->MakeShape(c.shape, /*is_static=*/false, rd.name + "/" + l.name);
      compound->addChildShape(ToBt(state->X_LF[i].inverse() * c.X_LC), child);
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(mb.get(), static_cast<int>(i) - 1);
    collider->setCollisionShape(compound.get());
    collider->setFriction(static_cast<btScalar>(wc.lateral_friction));
    collider->setSpinningFriction(static_cast<btScalar>(wc.spinning_friction));
    collider->setRollingFriction(static_cast<btScalar>(wc.rolling_friction));
    w.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    if (i == 0) {
      mb->setBaseCollider(collider.get());
    } else {
      mb->getLink(static_cast<int>(i) - 1).m_collider = collider.get();
    }
    impl_->shapes.push_back(std::move(compound));
    impl_->colliders.push_back(std::move(collider));
  }

  // Limits, motors on the coordinates, gears on the mimic joints.
  const double dt = wc.time_step_s;
  for (std::size_t ji = 0; ji < m.joints.size(); ++ji) {
    const JointDesc& j = m.joints[ji];
    if (!j.movable()) continue;
    const int link = j.child_link - 1;
    if (j.limited()) {
      impl_->constraints.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(
          mb.get(), link, static_cast<btScalar>(j.lower), static_cast<btScalar>(j.upper)));
      w.addMultiBodyConstraint(impl_->constraints.back().get());
    }
    if (j.mimic) {
      // velocity_leader + ratio * velocity_follower = 0 with ratio = -1 / multiplier.
      const JointMimic& mim = *j.mimic;
      const int leader = m.joints[static_cast<std::size_t>(mim.joint)].child_link - 1;
      auto gear = std::make_unique<btMultiBodyGearConstraint>(mb.get(), leader, mb.get(), link, btVector3(0, 0, 0),
                                                              btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
                                                              btMatrix3x3::getIdentity());
      gear->setGearRatio(static_cast<btScalar>(-1.0 / mim.multiplier));
      gear->setRelativePositionTarget(static_cast<btScalar>(-mim.offset / mim.multiplier));
      gear->setErp(0.1f);
      gear->setMaxAppliedImpulse(static_cast<btScalar>(kDefaultEffort * dt));
      w.addMultiBodyConstraint(gear.get());
      impl_->constraints.push_back(std::move(gear));
      continue;
    }
    const double effort = j.effort_limit > 0 ? j.effort_limit : kDefaultEffort;
    auto motor = std::make_unique<btMultiBodyJointMotor>(mb.get(), link, 0, static_cast<btScalar>(effort * dt));
    w.addMultiBodyConstraint(motor.get());
    state->actuated.push_back(static_cast<int>(ji));
    state->coordinate_links.push_back(link);
    state->motors.push_back(motor.get());
    state->effort.push_back(effort);
    impl_->constraints.push_back(std::move(motor));
  }
  impl_->multibodies.push_back(std::move(mb));

  // Initial configuration: the scene's joint values, 0 elsewhere.
  const int r = static_cast<int>(robots_.size());
  robots_.push_back(std::move(state));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robots_.back()->actuated.size()));
  for (std::size_t c = 0; c < robots_.back()->actuated.size(); ++c) {
    const std::string& name = m.joints[static_cast<std::size_t>(robots_.back()->actuated[c])].name;
    if (auto it = rd.initial_q.find(name); it != rd.initial_q.end()) q[static_cast<Eigen::Index>(c)] = it->second;
  }
  ResetJointPositions(r, q);
}

const RobotDesc& World::robot(int r) const { return robots_.at(static_cast<std::size_t>(r))->desc; }

Eigen::VectorXd World::JointPositions(int r) const {
  const RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  Eigen::VectorXd q(static_cast<Eigen::Index>(s.coordinate_links.size()));
  for (std::size_t c = 0; c < s.coordinate_links.size(); ++c) q[static_cast<Eigen::Index>(c)] = s.mb->getJointPos(s.coordinate_links[c]);
  return q;
}

Eigen::VectorXd World::JointVelocities(int r) const {
  const RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  Eigen::VectorXd v(static_cast<Eigen::Index>(s.coordinate_links.size()));
  for (std::size_t c = 0; c < s.coordinate_links.size(); ++c) v[static_cast<Eigen::Index>(c)] = s.mb->getJointVel(s.coordinate_links[c]);
  return v;
}

void World::ResetJointPositions(int r, const Eigen::VectorXd& q) {
  RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  const RobotModel& m = *s.desc.model;
  if (q.size() != static_cast<Eigen::Index>(s.actuated.size())) {
    throw std::invalid_argument("ResetJointPositions: " + std::to_string(q.size()) + " values for " +
                                std::to_string(s.actuated.size()) + " coordinates of '" + s.desc.name + "'");
  }
  std::vector<double> by_joint(m.joints.size(), 0.0);
  for (std::size_t c = 0; c < s.actuated.size(); ++c) by_joint[static_cast<std::size_t>(s.actuated[c])] = q[static_cast<Eigen::Index>(c)];
  for (std::size_t ji = 0; ji < m.joints.size(); ++ji) {
    const JointDesc& j = m.joints[ji];
    if (!j.movable()) continue;
    double qi = by_joint[ji];
    if (j.mimic) qi = j.mimic->multiplier * by_joint[static_cast<std::size_t>(j.mimic->joint)] + j.mimic->offset;
    s.mb->setJointPos(j.child_link - 1, static_cast<btScalar>(qi));
    s.mb->setJointVel(j.child_link - 1, 0);
  }
  for (auto* motor : s.motors) motor->setVelocityTarget(0);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  s.mb->forwardKinematics(scratch_q, scratch_v);
  s.mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
}

void World::SetJointVelocityTargets(int r, const Eigen::VectorXd& qdot) {
  RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  if (qdot.size() != static_cast<Eigen::Index>(s.motors.size())) {
    throw std::invalid_argument("SetJointVelocityTargets: wrong number of values for '" + s.desc.name + "'");
  }
  for (std::size_t c = 0; c < s.motors.size(); ++c) s.motors[c]->setVelocityTarget(static_cast<btScalar>(qdot[static_cast<Eigen::Index>(c)]));
}

void World::SetJointMaxEffort(int r, int coordinate, double max_effort) {
  RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  const auto c = static_cast<std::size_t>(coordinate);
  const double effort = max_effort > 0 ? max_effort : s.effort.at(c);
  s.motors.at(c)->setMaxAppliedImpulse(static_cast<btScalar>(effort * scene_.world.time_step_s));
}

Eigen::Isometry3d World::LinkPose(int r, int link) const {
  const RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  const RobotModel& m = *s.desc.model;
  // The model's kinematics from the base's pose and the joint positions.
  std::vector<int> chain;
  for (int l = link; l > 0; l = m.joints[static_cast<std::size_t>(m.links[static_cast<std::size_t>(l)].parent_joint)].parent_link) {
    chain.push_back(l);
  }
  Eigen::Isometry3d X = FromBt(s.mb->getBaseWorldTransform()) * s.X_LF[0].inverse();
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const JointDesc& j = m.joints[static_cast<std::size_t>(m.links[static_cast<std::size_t>(*it)].parent_joint)];
    X = X * j.X_PJ * JointMotion(j, j.movable() ? s.mb->getJointPos(*it - 1) : 0.0);
  }
  return X;
}

Eigen::Isometry3d World::BulletLinkPose(int r, int link) const {
  const RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  const auto l = static_cast<std::size_t>(link);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  s.mb->forwardKinematics(scratch_q, scratch_v);
  const btTransform X_WF = link == 0 ? s.mb->getBaseWorldTransform() : s.mb->getLink(link - 1).m_cachedWorldTransform;
  return FromBt(X_WF) * s.X_LF.at(l).inverse();
}

void World::VisualPoses(std::vector<Eigen::Isometry3d>& out) const {
  out.clear();
  for (const auto* b : bodies_) out.push_back(FromBt(b->getWorldTransform()));
  for (const auto& s : robots_) {
    const RobotModel& m = *s->desc.model;
    const std::size_t first = out.size();
    out.push_back(FromBt(s->mb->getBaseWorldTransform()) * s->X_LF[0].inverse());
    // Parents come before children: each link from its parent's pose.
    for (std::size_t i = 1; i < m.links.size(); ++i) {
      const JointDesc& j = m.joints[static_cast<std::size_t>(m.links[i].parent_joint)];
      const double q = j.movable() ? s->mb->getJointPos(static_cast<int>(i) - 1) : 0.0;
      out.push_back(out[first + static_cast<std::size_t>(j.parent_link)] * j.X_PJ * JointMotion(j, q));
    }
  }
}

std::vector<Eigen::Isometry3d> World::VisualPoses() const {
  std::vector<Eigen::Isometry3d> out;
  VisualPoses(out);
  return out;
}

World::~World() = default;

void World::Step() {
  // maxSubSteps = 0: exactly one step of the given length.
  impl_->world.stepSimulation(static_cast<btScalar>(scene_.world.time_step_s), 0);
  ++steps_;
}

void World::Step(int n) {
  for (int i = 0; i < n; ++i) Step();
}

Eigen::Isometry3d World::BodyPose(int i) const { return FromBt(bodies_.at(static_cast<std::size_t>(i))->getWorldTransform()); }

std::vector<Eigen::Isometry3d> World::BodyPoses() const {
  std::vector<Eigen::Isometry3d> out;
  BodyPoses(out);
  return out;
}

void World::BodyPoses(std::vector<Eigen::Isometry3d>& out) const {
  out.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) out[i] = FromBt(bodies_[i]->getWorldTransform());
}

Eigen::Vector3d World::BodyLinearVelocity(int i) const {
  return FromBt(bodies_.at(static_cast<std::size_t>(i))->getLinearVelocity());
}

bool World::BodyTouchesLink(int body, int r, int link, double max_distance_m) const {
  const btCollisionObject* a = bodies_.at(static_cast<std::size_t>(body));
  const RobotState& s = *robots_.at(static_cast<std::size_t>(r));
  const btCollisionObject* b =
      link == 0 ? s.mb->getBaseCollider() : s.mb->getLink(link - 1).m_collider;
  if (b == nullptr) return false;
  auto& d = impl_->dispatcher;
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    const btPersistentManifold* m = d.getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == a && m->getBody1() == b) || (m->getBody0() == b && m->getBody1() == a);
    if (!pair) continue;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      if (m->getContactPoint(k).getDistance() <= max_distance_m) return true;
    }
  }
  return false;
}

void World::SetBodyPose(int i, const Eigen::Isometry3d& X_WB) {
  btRigidBody* b = bodies_.at(static_cast<std::size_t>(i));
  if (!b->isKinematicObject()) throw std::logic_error("SetBodyPose: body " + std::to_string(i) + " is not kinematic");
  b->setWorldTransform(ToBt(X_WB));
  b->setInterpolationWorldTransform(b->getWorldTransform());
  impl_->world.updateSingleAabb(b);
}

std::vector<int> World::Penetrations(int i, double min_depth_m) const {
  struct Collector : btCollisionWorld::ContactResultCallback {
    const btCollisionObject* self = nullptr;
    double min_depth = 0.0;
    std::vector<const btCollisionObject*> hits;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                             const btCollisionObjectWrapper* b, int, int) override {
      if (cp.getDistance() < -min_depth) hits.push_back(a->getCollisionObject() == self ? b->getCollisionObject() : a->getCollisionObject());
      return 0;
    }
  } collector;
  collector.self = bodies_.at(static_cast<std::size_t>(i));
  collector.min_depth = min_depth_m;
  impl_->world.contactTest(const_cast<btRigidBody*>(bodies_[static_cast<std::size_t>(i)]), collector);
  std::vector<int> out;
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    if (static_cast<int>(k) == i) continue;
    if (std::find(collector.hits.begin(), collector.hits.end(), bodies_[k]) != collector.hits.end()) out.push_back(static_cast<int>(k));
  }
  return out;
}

int World::NumContacts() const {
  int n = 0;
  auto& d = impl_->dispatcher;
  for (int i = 0; i < d.getNumManifolds(); ++i) n += d.getManifoldByIndexInternal(i)->getNumContacts();
  return n;
}

btMultiBodyDynamicsWorld& World::bullet() { return impl_->world; }

}  // namespace pac
