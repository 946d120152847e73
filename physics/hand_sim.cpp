#include "physics/hand_sim.h"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.h"
#include "physics/grasp.h"
#include "physics/settle.h"

namespace graspcue::physics {
namespace {

// Bullet works in centimetres here. Its single-precision GJK has an absolute tolerance of 1e-3
// units (gGjkEpaPenetrationTolerance): in metres a fingertip sank up to 12 mm into a 5 cm
// cylinder before any contact appeared (measured); in centimetres the distances are exact to
// 1e-5 m. Lengths scale by kS, masses not, so forces scale by kS, torques and inertias by kS^2;
// spring stiffness (N/m) and damping (N s/m) are unchanged. Only this file sees Bullet units.
constexpr double kS = 100.0;

constexpr int kLinks = kHandJoints;  // x, y, z, yaw, then (azimuth, radial) per finger
constexpr int kObjectGroup = 1 << 6;
constexpr int kTableGroup = 1 << 7;
constexpr int kHandGroup = 1 << 8;
constexpr int kObstacleGroup = 1 << 9;

// Masses (kg): a light hand on a heavy, stiff arm. Featherstone's articulated-body algorithm is
// exact along the chain, so the mass ratios do not hurt.
constexpr double kArmLinkMass = 1.0;
constexpr double kPalmMass = 0.2;
constexpr double kCarriageMass = 0.01;
constexpr double kFingertipMass = 0.01;
constexpr double kArmMaxForce = 200.0;     // N (prismatic arm joints), N m (yaw)
constexpr double kAzimuthMaxTorque = 2.0;  // N m
constexpr double kServoGain = 60.0;        // 1/s: position error decay rate of the servos
constexpr double kPalmRadius = 0.02;
constexpr double kPalmHalfThickness = 0.005;

btVector3 to_bt(const Eigen::Vector3d& v_m) {
  return btVector3(v_m.x() * kS, v_m.y() * kS, v_m.z() * kS);
}
Eigen::Vector3d from_bt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()) / kS; }

// Inertia of a solid sphere of radius r_m (metres), in Bullet units.
btVector3 sphere_inertia(double mass, double r_m) {
  const double i = 0.4 * mass * r_m * r_m * kS * kS;
  return btVector3(i, i, i);
}

Eigen::Isometry3d to_eigen(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  }
  out.translation() = from_bt(t.getOrigin());
  return out;
}

// Minimum-jerk interpolation from q0 to q1 over duration T: position and velocity at time t.
void min_jerk(double q0, double q1, double t, double T, double* q, double* v) {
  if (T <= 0 || t >= T) {
    *q = q1;
    *v = 0;
    return;
  }
  const double s = std::max(0.0, t / T);
  const double s2 = s * s, s3 = s2 * s;
  *q = q0 + (q1 - q0) * (10 * s3 - 15 * s3 * s + 6 * s3 * s2);
  *v = (q1 - q0) / T * (30 * s2 - 60 * s3 + 30 * s3 * s);
}

// A joint's command, in SI units (m or rad; N or N m).
struct JointCommand {
  enum class Mode { kTrajectory, kVelocity, kSpring } mode = Mode::kTrajectory;
  double q0 = 0, q1 = 0, t0 = 0, duration = 0;  // trajectory; also the spring's rest-point ramp
  double velocity = 0;                          // velocity mode
  double stiffness = 0, damping = 0;            // spring mode
  double max_force = 0;
};

}  // namespace

// A Bullet world of the table and rigid objects: what a grasp's world and a scene's settling drop
// (settle_on_table) share. Members hold the world and its shapes; bodies added to `world` must be
// removed by their owner before it goes.
// The multibody solver, which also keeps the torsional friction torque it applied to each link
// of one multibody in the last step. Bullet writes a contact's normal and friction impulses back
// to its manifold points but the torsional friction impulses nowhere; a fingertip's force sensor
// (HandSim::fingertip_load) reads both. It watches the hand only when the lift test reads the
// sensors (grasp.lift_tests > 0); otherwise the finish is Bullet's own, with no extra loop.
class TorsionRecordingSolver : public btMultiBodyConstraintSolver {
 public:
  void watch(const btMultiBody* body, int links) {
    watched_ = body;
    torque_.assign(static_cast<size_t>(links), btVector3(0, 0, 0));
  }
  void clear_torques() {
    for (btVector3& t : torque_) t.setValue(0, 0, 0);
  }
  bool watching() const { return watched_ != nullptr; }
  // Bullet units (impulse x length), divided by the step by the reader.
  const btVector3& torsional_impulse(int link) const { return torque_[static_cast<size_t>(link)]; }

  btScalar solveGroupCacheFriendlyFinish(btCollisionObject** bodies, int num_bodies,
                                         const btContactSolverInfo& info) override {
    if (watched_ == nullptr) {
      return btMultiBodyConstraintSolver::solveGroupCacheFriendlyFinish(bodies, num_bodies, info);
    }
    for (const btMultiBodyConstraintArray* rows :
         {&m_multiBodyTorsionalFrictionContactConstraints,
          &m_multiBodySpinningFrictionContactConstraints}) {
      for (int i = 0; i < rows->size(); ++i) {
        const btMultiBodySolverConstraint& c = (*rows)[i];
        const btScalar impulse = c.m_appliedImpulse;
        if (c.m_multiBodyA == watched_ && c.m_linkA >= 0) {
          torque_[static_cast<size_t>(c.m_linkA)] += c.m_relpos1CrossNormal * impulse;
        }
        if (c.m_multiBodyB == watched_ && c.m_linkB >= 0) {
          torque_[static_cast<size_t>(c.m_linkB)] += c.m_relpos2CrossNormal * impulse;
        }
      }
    }
    return btMultiBodyConstraintSolver::solveGroupCacheFriendlyFinish(bodies, num_bodies, info);
  }

 private:
  const btMultiBody* watched_ = nullptr;
  std::vector<btVector3> torque_;
};

struct BulletWorld {
  GraspOptions options;
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<TorsionRecordingSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btRigidBody> table;

  explicit BulletWorld(const GraspOptions& options_in);
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;
  ~BulletWorld() {
    if (world && table) world->removeRigidBody(table.get());
  }

  btCollisionShape* keep(btCollisionShape* s) {
    shapes.emplace_back(s);
    return s;
  }

  // The object's shape in its body frame: the object frame moved to `origin` (the centre of mass)
  // and turned to `axes` when given.
  btCollisionShape* object_shape(const ObjectModel& obj, const ObjectSurface& surface,
                                 const Eigen::Vector3d& origin,
                                 const std::optional<Eigen::Matrix3d>& axes) {
    const double margin = options.collision_margin_m * kS;
    if (obj.kind == ShapeKind::kBox || obj.kind == ShapeKind::kCube) {
      // btBoxShape keeps its margin inside the given extents: the faces are exact.
      auto* s = new btBoxShape(to_bt(obj.size / 2));
      s->setMargin(margin);
      return keep(s);
    }
    if (obj.kind == ShapeKind::kCylinder) {
      // Exact, margin inside like the box.
      auto* s = new btCylinderShapeZ(to_bt(obj.size / 2));
      s->setMargin(margin);
      return keep(s);
    }
    // Polyhedra and meshes: the convex hull (or, for a decomposed mesh, a compound of the convex
    // parts), each shrunk by the margin that Bullet adds back, so the simulated faces lie where
    // the sensor's face planes are (edges rounded by the margin).
    if (surface.parts().size() == 1) {
      return keep(convex_shape(surface.parts().front(), margin, origin, axes));
    }
    auto* compound = new btCompoundShape(true, static_cast<int>(surface.parts().size()));
    btTransform identity;
    identity.setIdentity();
    for (const auto& part : surface.parts()) {
      compound->addChildShape(identity, keep(convex_shape(part, margin, origin, axes)));
    }
    compound->setMargin(margin);
    return keep(compound);
  }

  static btConvexHullShape* convex_shape(const ConvexHull& hull, double margin,
                                         const Eigen::Vector3d& origin,
                                         const std::optional<Eigen::Matrix3d>& axes) {
    std::vector<double> coords;
    for (const auto& v : hull.vertices) {
      const Eigen::Vector3d c =
          (axes ? Eigen::Vector3d(axes->transpose() * (v - origin)) : Eigen::Vector3d(v - origin)) *
          kS;
      coords.insert(coords.end(), {c.x(), c.y(), c.z()});
    }
    btConvexHullComputer shrunk;
    const double done = shrunk.compute(coords.data(), 3 * sizeof(double),
                                       static_cast<int>(coords.size() / 3), margin, 0.25);
    auto* s = new btConvexHullShape();
    if (done > 0 && shrunk.vertices.size() >= 4) {
      for (int i = 0; i < shrunk.vertices.size(); ++i) s->addPoint(shrunk.vertices[i], false);
      s->setMargin(done);
    } else {
      for (size_t i = 0; i < coords.size(); i += 3) {
        s->addPoint(btVector3(coords[i], coords[i + 1], coords[i + 2]), false);
      }
      s->setMargin(1e-3);
    }
    s->recalcLocalAabb();
    s->initializePolyhedralFeatures();
    return s;
  }

  // A dynamic rigid body of `obj` framed at its centre of mass (`*com_in_object`, object frame),
  // its axes turned onto the principal axes of an extruded object's inertia (`*body_axes`), at
  // `pose` raised by `lift_m`. Not yet in the world.
  std::unique_ptr<btRigidBody> object_body(const ObjectModel& obj, const ObjectSurface& surface,
                                           const Pose2D& pose, double lift_m,
                                           Eigen::Vector3d* com_in_object,
                                           std::optional<Eigen::Matrix3d>* body_axes);
};

struct HandSim::Impl : BulletWorld {
  using BulletWorld::BulletWorld;
  std::unique_ptr<btRigidBody> object;
  std::vector<std::unique_ptr<btRigidBody>> obstacles;
  std::unique_ptr<btMultiBody> hand;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;
  std::array<JointCommand, kLinks> commands;
  std::array<bool, kLinks> prismatic = {true, true,  true, false, false,
                                        true, false, true, false, true};
  std::array<const btCollisionObject*, 3> fingertips = {nullptr, nullptr, nullptr};
  const btCollisionObject* palm = nullptr;
  Eigen::Vector3d com_in_object = Eigen::Vector3d::Zero();  // body frame origin, object frame
  // Extruded polygons: the body frame's axes in the object frame, the principal axes of inertia
  // (a turn about z); empty for the other kinds, whose body axes are the object's.
  std::optional<Eigen::Matrix3d> body_axes;

  ~Impl() {
    if (!world) return;
    for (auto& m : motors) world->removeMultiBodyConstraint(m.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    if (hand) world->removeMultiBody(hand.get());
    if (object) world->removeRigidBody(object.get());
    for (auto& o : obstacles) world->removeRigidBody(o.get());
  }

  // Joint position / velocity in SI units.
  double q(int j) const { return hand->getJointPos(j) / (prismatic[j] ? kS : 1.0); }
  double qd(int j) const { return hand->getJointVel(j) / (prismatic[j] ? kS : 1.0); }
  // Scale of a joint's generalised force (N -> Bullet for prismatic, N m for revolute).
  double force_scale(int j) const { return prismatic[j] ? kS : kS * kS; }
};

BulletWorld::BulletWorld(const GraspOptions& options_in) : options(options_in) {
  BulletWorld& s = *this;
  s.config = std::make_unique<btDefaultCollisionConfiguration>();
  // Several manifold points per convex pair from the first touch: a fingertip's line contact and
  // the object's face on the table are held by more than one point at once.
  s.config->setConvexConvexMultipointIterations(3, 3);
  s.config->setPlaneConvexMultipointIterations(3, 3);
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.config.get());
  s.broadphase = std::make_unique<btDbvtBroadphase>();
  s.solver = std::make_unique<TorsionRecordingSolver>();
  s.world = std::make_unique<btMultiBodyDynamicsWorld>(s.dispatcher.get(), s.broadphase.get(),
                                                       s.solver.get(), s.config.get());
  btMultiBodyDynamicsWorld& world = *s.world;
  world.setGravity(btVector3(0, 0, -9.81 * kS));
  world.getDispatchInfo().m_deterministicOverlappingPairs = true;
  btContactSolverInfo& info = world.getSolverInfo();
  info.m_numIterations = options.solver_iterations;
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_USE_2_FRICTION_DIRECTIONS;
  info.m_erp2 = options.contact_erp;
  info.m_frictionERP = options.contact_erp;
  info.m_timeStep = options.time_step_s;

  // Table: a thick static slab whose top is z = 0.
  {
    auto* shape =
        s.keep(new btBoxShape(to_bt(Eigen::Vector3d(kTableHalfExtentM, kTableHalfExtentM, 0.05))));
    shape->setMargin(0.001 * kS);
    btTransform t;
    t.setIdentity();
    t.setOrigin(to_bt(Eigen::Vector3d(0, 0, -0.05)));
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, shape);
    ci.m_startWorldTransform = t;
    ci.m_friction = options.table_friction;
    s.table = std::make_unique<btRigidBody>(ci);
    world.addRigidBody(s.table.get(), kTableGroup, kObjectGroup);
  }
}

std::unique_ptr<btRigidBody> BulletWorld::object_body(const ObjectModel& obj,
                                                      const ObjectSurface& surface,
                                                      const Pose2D& pose, double lift_m,
                                                      Eigen::Vector3d* com_in_object,
                                                      std::optional<Eigen::Matrix3d>* body_axes) {
  *com_in_object = surface.centre_of_mass();
  btVector3 inertia(0, 0, 0);
  double principal_turn = 0;  // rad about z, object frame to body frame
  if (surface.inertia()) {
    // The exact inertia of the parts and their densities. An extruded solid of uniform height
    // has no xz or yz products about its centre of mass, so z is a principal axis and a turn
    // about it by phi, tan(2 phi) = 2 I_xy / (I_xx - I_yy), diagonalises the rest.
    const Eigen::Matrix3d& I = *surface.inertia();
    principal_turn = 0.5 * std::atan2(2 * I(0, 1), I(0, 0) - I(1, 1));
    const Eigen::Matrix3d axes =
        Eigen::AngleAxisd(principal_turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    *body_axes = axes;
    const Eigen::Vector3d diag = (axes.transpose() * I * axes).diagonal();
    inertia = btVector3(diag.x(), diag.y(), diag.z()) * (kS * kS);
  }
  btCollisionShape* shape = object_shape(obj, surface, *com_in_object, *body_axes);
  if (!surface.inertia()) shape->calculateLocalInertia(obj.mass_kg, inertia);
  Eigen::Vector3d com_world = pose_point(pose, *com_in_object);
  com_world.z() += lift_m;
  btTransform t;
  t.setIdentity();
  t.setOrigin(to_bt(com_world));
  t.setRotation(btQuaternion(btVector3(0, 0, 1), deg_to_rad(pose.yaw_deg) + principal_turn));
  btRigidBody::btRigidBodyConstructionInfo ci(obj.mass_kg, nullptr, shape, inertia);
  ci.m_startWorldTransform = t;
  ci.m_friction = obj.friction;
  ci.m_restitution = 0;
  auto body = std::make_unique<btRigidBody>(ci);
  body->setActivationState(DISABLE_DEACTIVATION);
  if (options.friction_anchors) {
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
  }
  return body;
}

HandSim::HandSim(const HandSimSetup& setup, const GraspOptions& options)
    : impl_(std::make_unique<Impl>(options)), dt_(options.time_step_s) {
  if (!setup.world.object || !setup.world.surface) {
    throw std::invalid_argument("HandSim: no object");
  }
  Impl& s = *impl_;
  btMultiBodyDynamicsWorld& world = *s.world;

  // Object: a rigid body whose frame is its centre of mass, resting on the table.
  s.object = s.object_body(*setup.world.object, *setup.world.surface, setup.world.object_pose, 0.0,
                           &s.com_in_object, &s.body_axes);
  world.addRigidBody(s.object.get(), kObjectGroup, kTableGroup | kHandGroup | kObstacleGroup);

  // Further objects: fixed where they stand (their shapes as the object's, body frame = object
  // frame; a static body needs no centre of mass).
  for (const WorldSetup::Obstacle& o : setup.world.obstacles) {
    if (!o.object || !o.surface) throw std::invalid_argument("HandSim: obstacle without object");
    btCompoundShape* placed = new btCompoundShape(true, 1);
    s.keep(placed);
    const Eigen::Vector3d com = o.surface->centre_of_mass();
    btCollisionShape* shape = s.object_shape(*o.object, *o.surface, com, std::nullopt);
    // object_shape() centres the shape on the surface's centre of mass (the body frame); put it
    // back into the object frame.
    btTransform local;
    local.setIdentity();
    local.setOrigin(to_bt(com));
    placed->addChildShape(local, shape);
    btTransform t;
    t.setIdentity();
    t.setOrigin(to_bt(pose_point(o.pose, Eigen::Vector3d::Zero())));
    t.setRotation(btQuaternion(btVector3(0, 0, 1), deg_to_rad(o.pose.yaw_deg)));
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, placed);
    ci.m_startWorldTransform = t;
    ci.m_friction = o.object->friction;
    ci.m_restitution = 0;
    s.obstacles.push_back(std::make_unique<btRigidBody>(ci));
    world.addRigidBody(s.obstacles.back().get(), kObstacleGroup, kHandGroup | kObjectGroup);
  }

  // Arm and hand: one fixed-base multibody.
  {
    auto mb = std::make_unique<btMultiBody>(kLinks, 1.0, btVector3(1, 1, 1), true, false);
    const btQuaternion id = btQuaternion::getIdentity();
    const btVector3 zero(0, 0, 0);
    mb->setupPrismatic(0, kArmLinkMass, sphere_inertia(kArmLinkMass, 0.05), -1, id,
                       btVector3(1, 0, 0), zero, zero, true);
    mb->setupPrismatic(1, kArmLinkMass, sphere_inertia(kArmLinkMass, 0.05), 0, id,
                       btVector3(0, 1, 0), zero, zero, true);
    mb->setupPrismatic(2, kArmLinkMass, sphere_inertia(kArmLinkMass, 0.05), 1, id,
                       btVector3(0, 0, 1), zero, zero, true);
    mb->setupRevolute(3, kPalmMass, sphere_inertia(kPalmMass, kPalmRadius), 2, id,
                      btVector3(0, 0, 1), zero, zero, true);
    const btVector3 tip_drop = to_bt(Eigen::Vector3d(0, 0, -options.finger_length_m));
    for (int f = 0; f < 3; ++f) {
      mb->setupRevolute(azimuth_dof(f), kCarriageMass, sphere_inertia(kCarriageMass, 0.01), 3, id,
                        btVector3(0, 0, 1), zero, zero, true);
      mb->setupPrismatic(radial_dof(f), kFingertipMass,
                         sphere_inertia(kFingertipMass, options.fingertip_radius_m), azimuth_dof(f),
                         id, btVector3(1, 0, 0), tip_drop, zero, true);
    }
    mb->finalizeMultiDof();
    mb->setHasSelfCollision(false);
    mb->setCanSleep(false);
    mb->setLinearDamping(0);
    mb->setAngularDamping(0);
    btTransform base;
    base.setIdentity();
    mb->setBaseWorldTransform(base);
    const HandStart& h = setup.hand;
    const double palm_z = h.tip_height_m + options.finger_length_m;
    mb->setJointPos(0, h.hand_xy.x() * kS);
    mb->setJointPos(1, h.hand_xy.y() * kS);
    mb->setJointPos(2, palm_z * kS);
    mb->setJointPos(3, h.hand_yaw_rad);
    for (int f = 0; f < 3; ++f) {
      mb->setJointPos(azimuth_dof(f), h.azimuth_rad[f]);
      mb->setJointPos(radial_dof(f), h.open_radius_m * kS);
    }
    world.addMultiBody(mb.get(), kHandGroup, kObjectGroup | kObstacleGroup);

    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_v;
    mb->forwardKinematics(scratch_q, scratch_v);
    auto add_collider = [&](int link, btCollisionShape* shape, int mask) {
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), link);
      col->setCollisionShape(shape);
      col->setRestitution(0);
      world.addCollisionObject(col.get(), kHandGroup, mask);
      if (link < 0) {
        mb->setBaseCollider(col.get());
      } else {
        mb->getLink(link).m_collider = col.get();
      }
      btMultiBodyLinkCollider* raw = col.get();
      s.colliders.push_back(std::move(col));
      return raw;
    };
    // Colliders that touch nothing on the base and on every link without a shape: Bullet 3.24
    // files a joint motor under the simulation island of its link's (or its parent's) collider
    // and never solves a motor that has neither (measured: the arm fell freely).
    auto* dummy_shape = s.keep(new btSphereShape(0.1));
    for (int link : {-1, 0, 1, 2, azimuth_dof(0), azimuth_dof(1), azimuth_dof(2)}) {
      add_collider(link, dummy_shape, 0);
    }
    // The palm: a disc above the object. The fingertips: vertical capsules.
    s.palm = add_collider(3,
                          s.keep(new btCylinderShapeZ(to_bt(
                              Eigen::Vector3d(kPalmRadius, kPalmRadius, kPalmHalfThickness)))),
                          kObjectGroup | kObstacleGroup);
    auto* tip_shape = s.keep(
        new btCapsuleShapeZ(options.fingertip_radius_m * kS, options.fingertip_length_m * kS));
    for (int f = 0; f < 3; ++f) {
      btMultiBodyLinkCollider* col =
          add_collider(radial_dof(f), tip_shape, kObjectGroup | kObstacleGroup);
      col->setFriction(options.fingertip_friction);
      col->setSpinningFriction(options.fingertip_spinning_friction * kS);
      if (options.friction_anchors) {
        col->setCollisionFlags(col->getCollisionFlags() |
                               btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      }
      s.fingertips[f] = col;
    }
    mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);

    // One motor per joint; every joint starts holding its initial position.
    for (int j = 0; j < kLinks; ++j) {
      auto motor = std::make_unique<btMultiBodyJointMotor>(mb.get(), j, 0.0, 0.0);
      world.addMultiBodyConstraint(motor.get());
      s.motors.push_back(std::move(motor));
      JointCommand& c = s.commands[j];
      c.mode = JointCommand::Mode::kTrajectory;
      c.q0 = c.q1 = mb->getJointPos(j) / (s.prismatic[j] ? kS : 1.0);
      c.duration = 0;
      c.max_force = kArmMaxForce;
    }
    for (int f = 0; f < 3; ++f) {
      s.commands[azimuth_dof(f)].max_force = kAzimuthMaxTorque;
      s.commands[radial_dof(f)].max_force = options.squeeze_force_n;
    }
    if (options.lift_tests > 0) s.solver->watch(mb.get(), kLinks);
    s.hand = std::move(mb);
  }
}

HandSim::~HandSim() = default;

void HandSim::step() {
  Impl& s = *impl_;
  if (fault_ && fault_->at_step == steps_) apply_fault(*fault_);
  const double t = time();
  const double kp = kServoGain * dt_;
  for (int j = 0; j < kLinks; ++j) {
    const JointCommand& c = s.commands[j];
    btMultiBodyJointMotor& m = *s.motors[j];
    const double unit = s.prismatic[j] ? kS : 1.0;  // joint coordinate scale
    if (c.mode == JointCommand::Mode::kSpring) {
      // Impedance control: a joint force, not a constraint, so that opposing fingers settle where
      // their forces balance instead of drifting together as saturated force limits do.
      m.setMaxAppliedImpulse(0);    // Bullet skips a motor whose impulse limit is zero
      double rest = 0, rest_v = 0;  // the rest point moves in smoothly: no impact at the start
      min_jerk(c.q0, c.q1, t + dt_ - c.t0, c.duration, &rest, &rest_v);
      const double force =
          std::clamp(c.stiffness * (rest - s.q(j)) - c.damping * (s.qd(j) - rest_v), -c.max_force,
                     c.max_force);
      s.hand->addJointTorque(j, force * s.force_scale(j));
      continue;
    }
    m.setMaxAppliedImpulse(c.max_force * s.force_scale(j) * dt_);
    if (c.mode == JointCommand::Mode::kVelocity) {
      m.setPositionTarget(0, 0);
      m.setVelocityTarget(c.velocity * unit, 1);
    } else {
      double q = 0, v = 0;
      min_jerk(c.q0, c.q1, t + dt_ - c.t0, c.duration, &q, &v);
      m.setPositionTarget(q * unit, kp);
      m.setVelocityTarget(v * unit, 1);
    }
  }
  s.solver->clear_torques();
  if (timing_) {
    const auto t0 = std::chrono::steady_clock::now();
    s.world->stepSimulation(dt_, 0, dt_);
    step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    s.world->stepSimulation(dt_, 0, dt_);
  }
  ++steps_;
  if (timing_) {
    const auto t0 = std::chrono::steady_clock::now();
    check_health();
    health_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    check_health();
  }
}

HealthSample HandSim::health_sample() const {
  const Impl& s = *impl_;
  HealthSample out;
  const btRigidBody& o = *s.object;
  out.object_position = from_bt(o.getCenterOfMassPosition());
  const btQuaternion q = o.getOrientation();
  out.object_orientation = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  out.object_velocity = from_bt(o.getLinearVelocity());
  const btVector3& w = o.getAngularVelocity();  // rad/s: angles do not scale
  out.object_angular_velocity = Eigen::Vector3d(w.x(), w.y(), w.z());
  for (int j = 0; j < kLinks; ++j) {
    out.joints[j].position = s.q(j);
    out.joints[j].velocity = s.qd(j);
    out.joints[j].prismatic = s.prismatic[j];
  }
  // Every manifold of this world involves the object (the table and the hand collide only with
  // it; the shapeless links' colliders collide with nothing).
  double min_distance = 0;
  bool any = false;
  const int n = s.dispatcher->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = s.dispatcher->getInternalManifoldPointer()[i];
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const double d = m->getContactPoint(k).getDistance() / kS;
      if (!any || d < min_distance || !std::isfinite(d)) min_distance = d;
      any = true;
      if (!std::isfinite(d)) break;
    }
  }
  out.min_contact_distance_m = min_distance;
  out.held = held_;
  return out;
}

void HandSim::check_health() {
  const HealthSample sample = health_sample();
  update_peaks(sample, &health_peaks_);
  if (health_issue_.check != HealthCheck::kNone) return;  // the first failure is the one kept
  health_issue_ = check_state(sample);
  if (health_issue_.check != HealthCheck::kNone) health_step_ = steps_;
}

void HandSim::apply_fault(const SimFault& fault) {
  btRigidBody& o = *impl_->object;
  if (fault.object_velocity) o.setLinearVelocity(to_bt(*fault.object_velocity));
  if (fault.object_angular_velocity) {
    const Eigen::Vector3d& w = *fault.object_angular_velocity;
    o.setAngularVelocity(btVector3(w.x(), w.y(), w.z()));
  }
  if (!fault.object_translation.isZero()) {
    btTransform t = o.getCenterOfMassTransform();
    t.setOrigin(t.getOrigin() + to_bt(fault.object_translation));
    o.setCenterOfMassTransform(t);
  }
}

double HandSim::finger_radius(int f) const { return impl_->q(radial_dof(f)); }
double HandSim::finger_azimuth(int f) const { return impl_->q(azimuth_dof(f)); }
double HandSim::arm_z() const { return impl_->q(arm_z_dof()); }
Eigen::Vector2d HandSim::arm_xy() const { return {impl_->q(arm_x_dof()), impl_->q(arm_y_dof())}; }

namespace {
void start_trajectory(JointCommand& c, double q_now, double target, double peak_speed, double t_now,
                      double dt) {
  c.mode = JointCommand::Mode::kTrajectory;
  c.q0 = q_now;
  c.q1 = target;
  c.t0 = t_now;
  // A minimum-jerk move peaks at 1.875 times its mean speed.
  c.duration = std::max(2 * dt, 1.875 * std::fabs(target - q_now) / peak_speed);
}
}  // namespace

void HandSim::move_finger_radius(int f, double target, double peak_speed, double max_force) {
  JointCommand& c = impl_->commands[radial_dof(f)];
  start_trajectory(c, finger_radius(f), target, peak_speed, time(), dt_);
  c.max_force = max_force;
}

void HandSim::move_finger_azimuth(int f, double target_rad, double peak_speed_rad) {
  JointCommand& c = impl_->commands[azimuth_dof(f)];
  const double now = finger_azimuth(f);
  const double target = now + wrap_signed_rad(target_rad - now);
  start_trajectory(c, now, target, peak_speed_rad, time(), dt_);
}

void HandSim::close_finger(int f, double speed, double max_force) {
  JointCommand& c = impl_->commands[radial_dof(f)];
  c.mode = JointCommand::Mode::kVelocity;
  c.velocity = -speed;
  c.max_force = max_force;
}

void HandSim::squeeze_finger(int f, double force, double depth, double ramp_s) {
  JointCommand& c = impl_->commands[radial_dof(f)];
  c.mode = JointCommand::Mode::kSpring;
  c.q0 = finger_radius(f);
  c.q1 = c.q0 - depth;
  c.t0 = time();
  c.duration = ramp_s;
  c.stiffness = force / depth;
  // Critical damping of the fingertip alone, capped where explicit integration stays stable.
  c.damping = std::min(2 * std::sqrt(c.stiffness * kFingertipMass), 0.5 * kFingertipMass / dt_);
  c.max_force = 2 * force;
}

void HandSim::hold_finger(int f, double max_force) {
  JointCommand& c = impl_->commands[radial_dof(f)];
  c.mode = JointCommand::Mode::kTrajectory;
  c.q0 = c.q1 = finger_radius(f);
  c.duration = 0;
  c.max_force = max_force;
}

void HandSim::move_arm_z(double target, double duration) {
  JointCommand& c = impl_->commands[arm_z_dof()];
  c.mode = JointCommand::Mode::kTrajectory;
  c.q0 = arm_z();
  c.q1 = target;
  c.t0 = time();
  c.duration = std::max(2 * dt_, duration);
}

void HandSim::move_arm_xy(const Eigen::Vector2d& target, double duration) {
  const Eigen::Vector2d now = arm_xy();
  for (const int axis : {0, 1}) {
    JointCommand& c = impl_->commands[axis == 0 ? arm_x_dof() : arm_y_dof()];
    c.mode = JointCommand::Mode::kTrajectory;
    c.q0 = now[axis];
    c.q1 = target[axis];
    c.t0 = time();
    c.duration = std::max(2 * dt_, duration);
  }
}

bool HandSim::motion_done(int dof) const {
  const JointCommand& c = impl_->commands[dof];
  if (c.mode != JointCommand::Mode::kTrajectory) return false;
  return time() >= c.t0 + c.duration;
}

RawTouch HandSim::finger_touch(int f, double max_distance) const {
  const Impl& s = *impl_;
  RawTouch out;
  const btCollisionObject* tip = s.fingertips[f];
  const btCollisionObject* obj = s.object.get();
  btVector3 sum(0, 0, 0);
  double min_distance = 0;
  const int n = s.dispatcher->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = s.dispatcher->getInternalManifoldPointer()[i];
    const bool obj_is_b = m->getBody0() == tip && m->getBody1() == obj;
    const bool obj_is_a = m->getBody0() == obj && m->getBody1() == tip;
    if (!obj_is_a && !obj_is_b) continue;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const btManifoldPoint& p = m->getContactPoint(k);
      const double d = p.getDistance() / kS;
      if (d > max_distance) continue;
      if (out.points == 0 || d < min_distance) min_distance = d;
      ++out.points;
      out.normal_impulse += p.getAppliedImpulse() / kS;
      sum += obj_is_b ? p.getPositionWorldOnB() : p.getPositionWorldOnA();
    }
  }
  if (out.points > 0) {
    out.touching = true;
    out.min_distance = min_distance;
    out.point_world = from_bt(sum) / out.points;
  }
  return out;
}

HandSim::Load HandSim::fingertip_load(int f, const Eigen::Vector3d& about_world) const {
  const Impl& s = *impl_;
  if (!s.solver->watching()) {
    throw std::logic_error("HandSim::fingertip_load needs grasp.lift_tests > 0");
  }
  const btMultibodyLink& link = s.hand->getLink(radial_dof(f));
  Load out;
  out.force = from_bt(link.m_appliedConstraintForce);
  const Eigen::Vector3d torque =
      Eigen::Vector3d(link.m_appliedConstraintTorque.x(), link.m_appliedConstraintTorque.y(),
                      link.m_appliedConstraintTorque.z()) /
      (kS * kS);
  const Eigen::Vector3d at = from_bt(link.m_cachedWorldTransform.getOrigin());
  const btVector3& twist = s.solver->torsional_impulse(radial_dof(f));
  const Eigen::Vector3d torsion =
      Eigen::Vector3d(twist.x(), twist.y(), twist.z()) / (kS * kS * dt_);
  out.moment = torque + torsion + (at - about_world).cross(out.force);
  return out;
}

bool HandSim::fingertip_on_obstacle(int f, double depth) const {
  const Impl& s = *impl_;
  struct Deepest : btCollisionWorld::ContactResultCallback {
    double distance = 0;  // Bullet units, negative inside
    btScalar addSingleResult(btManifoldPoint& p, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      distance = std::min(distance, static_cast<double>(p.getDistance()));
      return 0;
    }
  };
  for (const auto& o : s.obstacles) {
    Deepest deepest;
    s.world->contactPairTest(const_cast<btCollisionObject*>(s.fingertips[f]), o.get(), deepest);
    if (-deepest.distance / kS > depth) return true;
  }
  return false;
}

Eigen::Vector3d HandSim::fingertip_centre_world(int f) const {
  return from_bt(impl_->fingertips[f]->getWorldTransform().getOrigin());
}

namespace {
// The object frame in the world of a body framed at the object's centre of mass (and turned to
// its principal axes when `body_axes` is set).
Eigen::Isometry3d object_in_world(const btRigidBody& body, const Eigen::Vector3d& com_in_object,
                                  const std::optional<Eigen::Matrix3d>& body_axes) {
  Eigen::Isometry3d t = to_eigen(body.getWorldTransform());
  if (body_axes) {
    return t * Eigen::Isometry3d(body_axes->transpose()) * Eigen::Translation3d(-com_in_object);
  }
  return t * Eigen::Translation3d(-com_in_object);
}
}  // namespace

Eigen::Isometry3d HandSim::world_from_object() const {
  return object_in_world(*impl_->object, impl_->com_in_object, impl_->body_axes);
}

SettleOutcome settle_on_table(const std::vector<SettleObject>& objects, const GraspOptions& options,
                              double drop_m, double seconds) {
  BulletWorld w(options);
  struct Settling {
    std::unique_ptr<btRigidBody> body;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    std::optional<Eigen::Matrix3d> axes;
  };
  std::vector<Settling> bodies(objects.size());
  for (size_t k = 0; k < objects.size(); ++k) {
    if (!objects[k].object || !objects[k].surface) {
      throw std::invalid_argument("settle_on_table: an object without its surface");
    }
    Settling& b = bodies[k];
    b.body = w.object_body(*objects[k].object, *objects[k].surface, objects[k].pose, drop_m, &b.com,
                           &b.axes);
    w.world->addRigidBody(b.body.get(), kObjectGroup, kTableGroup | kObjectGroup);
  }
  const double dt = options.time_step_s;
  const auto steps = static_cast<int64_t>(std::ceil(seconds / dt));
  for (int64_t i = 0; i < steps; ++i) w.world->stepSimulation(dt, 0, dt);
  SettleOutcome out;
  for (size_t k = 0; k < objects.size(); ++k) {
    const Settling& b = bodies[k];
    const Eigen::Isometry3d T_world_object = object_in_world(*b.body, b.com, b.axes);
    const Eigen::Vector3d x_axis = T_world_object.linear().col(0);
    const Eigen::Vector3d z_axis = T_world_object.linear().col(2);
    Pose2D p;
    p.x = T_world_object.translation().x();
    p.y = T_world_object.translation().y();
    p.yaw_deg = wrap_deg(rad_to_deg(std::atan2(x_axis.y(), x_axis.x())));
    out.poses.push_back(p);
    out.max_tilt_deg =
        std::max(out.max_tilt_deg, rad_to_deg(std::acos(std::clamp(z_axis.z(), -1.0, 1.0))));
    out.max_height_m = std::max(out.max_height_m, std::fabs(T_world_object.translation().z()));
    out.max_speed_mps = std::max(out.max_speed_mps, from_bt(b.body->getLinearVelocity()).norm());
    out.max_shift_m =
        std::max(out.max_shift_m, std::hypot(p.x - objects[k].pose.x, p.y - objects[k].pose.y));
  }
  for (auto& b : bodies) w.world->removeRigidBody(b.body.get());
  return out;
}

Eigen::Isometry3d HandSim::world_from_palm() const {
  return to_eigen(impl_->palm->getWorldTransform());
}

double palm_underside_m(const GraspOptions& options) {
  return options.tip_height_m + options.finger_length_m - kPalmHalfThickness;
}

namespace {
// A length for a message, to 0.1 mm.
std::string metres_text(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", m);
  return buf;
}
}  // namespace

bool tip_height_suits(double height_m, const GraspOptions& options, std::string* why) {
  const double palm = palm_underside_m(options);
  const double line_bottom = options.tip_height_m - options.fingertip_length_m / 2;
  const std::string head = "grasp.tip_height_m: " + metres_text(options.tip_height_m) + " m";
  if (!(height_m < palm)) {
    if (why) {
      *why = head + " puts the palm's underside at " + metres_text(palm) +
             " m, not above the object's top at " + metres_text(height_m) + " m";
    }
    return false;
  }
  if (!(height_m > line_bottom)) {
    if (why) {
      *why = head + " puts the fingertips' line contact (from " + metres_text(line_bottom) +
             " m up) above the object's top at " + metres_text(height_m) + " m";
    }
    return false;
  }
  return true;
}

HandStart hand_start(const Eigen::Vector2d& hand_xy, double orientation_deg, int fingers,
                     std::optional<double> open_radius_m, const GraspOptions& options,
                     const std::vector<double>& azimuths_deg) {
  HandStart start;
  start.hand_xy = hand_xy;
  start.hand_yaw_rad = deg_to_rad(orientation_deg);
  start.tip_height_m = options.tip_height_m;
  start.open_radius_m = open_radius_m.value_or(options.open_radius_m);
  start.azimuth_rad = {0, 0, kPi / 2};  // with 2 fingers, finger 2 stays parked at 90 deg
  const std::vector<double> azimuths =
      azimuths_deg.empty() ? nominal_azimuths_deg(fingers) : azimuths_deg;
  for (size_t f = 0; f < azimuths.size() && f < 3; ++f) {
    start.azimuth_rad[f] = deg_to_rad(azimuths[f]);
  }
  return start;
}

std::vector<double> nominal_azimuths_deg(int fingers) {
  return fingers == 2 ? std::vector<double>{0, 180} : std::vector<double>{0, 120, -120};
}

int64_t raw_step_world(const HandSimSetup& setup, const GraspOptions& options, int64_t steps,
                       bool squeeze) {
  HandSim sim(setup, options);
  HandSim::Impl& s = *sim.impl_;
  for (int j = 0; j < kLinks; ++j) {
    btMultiBodyJointMotor& m = *s.motors[j];
    m.setMaxAppliedImpulse(s.commands[j].max_force * s.force_scale(j) * sim.dt());
    m.setPositionTarget(s.hand->getJointPos(j), kServoGain * sim.dt());
    m.setVelocityTarget(0, 1);
  }
  if (squeeze) {
    for (int f = 0; f < 3; ++f) {
      btMultiBodyJointMotor& m = *s.motors[HandSim::radial_dof(f)];
      m.setMaxAppliedImpulse(options.squeeze_force_n * kS * sim.dt());
      m.setPositionTarget(0, 0);
      m.setVelocityTarget(-options.close_speed_mps * kS, 1);
    }
  }
  for (int64_t i = 0; i < steps; ++i) s.world->stepSimulation(sim.dt(), 0, sim.dt());
  return steps;
}

}  // namespace graspcue::physics
