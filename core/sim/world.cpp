#include "core/sim/world.h"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include "core/sim/bullet_convert.h"
#include "core/util/error.h"

namespace pac {

namespace {
// Bullet's default 4 cm margin around convex hulls would float meshes visibly
// above what they rest on; 1 mm keeps contacts stable at 240 Hz.
constexpr btScalar kHullMargin = 0.001f;
}  // namespace

struct World::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleIndexVertexArray>> mesh_arrays;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  btCollisionShape* MakeShape(const BodyDesc& b) {
    const Shape& s = b.shape;
    std::unique_ptr<btCollisionShape> shape;
    switch (s.type) {
      case ShapeType::kBox:
        shape = std::make_unique<btBoxShape>(ToBt(Eigen::Vector3d(0.5 * s.size)));
        break;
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
      case ShapeType::kMesh: {
        if (s.mesh == nullptr || s.mesh->indices.empty()) throw UsageError("body '" + b.name + "' has an empty mesh");
        if (b.mass_kg == 0.0) {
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
          shape = std::move(hull);
        }
        break;
      }
    }
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }
};

World::World(const SceneDesc& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  scene_.Validate();
  const WorldConfig& wc = scene_.world;
  auto& w = impl_->world;
  w.setGravity(btVector3(0, 0, static_cast<btScalar>(wc.gravity_mps2)));
  w.getSolverInfo().m_numIterations = wc.solver_iterations;
  // Deterministic order of constraint solving: no randomisation.
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;

  for (const BodyDesc& b : scene_.bodies) {
    btCollisionShape* shape = impl_->MakeShape(b);
    const auto mass = static_cast<btScalar>(b.mass_kg);
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = ToBt(b.X_WB);
    info.m_friction = static_cast<btScalar>(b.lateral_friction.value_or(wc.lateral_friction));
    info.m_spinningFriction = static_cast<btScalar>(b.spinning_friction.value_or(wc.spinning_friction));
    info.m_rollingFriction = static_cast<btScalar>(wc.rolling_friction);
    info.m_restitution = static_cast<btScalar>(wc.restitution);
    auto body = std::make_unique<btRigidBody>(info);
    if (mass > 0) body->setActivationState(DISABLE_DEACTIVATION);
    w.addRigidBody(body.get());
    bodies_.push_back(body.get());
    impl_->bodies.push_back(std::move(body));
  }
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

int World::NumContacts() const {
  int n = 0;
  auto& d = impl_->dispatcher;
  for (int i = 0; i < d.getNumManifolds(); ++i) n += d.getManifoldByIndexInternal(i)->getNumContacts();
  return n;
}

btMultiBodyDynamicsWorld& World::bullet() { return impl_->world; }

}  // namespace pac
