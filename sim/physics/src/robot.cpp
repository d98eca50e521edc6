#include "trail/physics/robot.hpp"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace trail::physics {
namespace {

btVector3 ToBt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
Eigen::Vector3d ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

double RampTowards(double current, double target, double up, double down) {
  // Speeding up (in magnitude) is limited by `up`, slowing down by `down`.
  const double delta = target - current;
  const bool slowing = std::abs(target) < std::abs(current) || target * current < 0;
  const double limit = slowing ? down : up;
  return current + std::clamp(delta, -limit, limit);
}

// Rolling resistance: the torque c_rr r N against a wheel's roll over the
// ground, the motor's to overcome. Bullet's own rolling friction is not
// used: its solver caps the rolling impulse at the friction coefficient
// itself, so the resistance it gives depends on the step (the torque that
// starts the robot was 0.4-0.7 of c_rr r N at 100 Hz, ~0.7 at 200 Hz,
// 1.1-1.4 at 800 Hz). This is one solver row between the wheel
// and the still ground: the wheel's spin about its axle held at zero with
// at most c_rr r N dt of impulse, solved with the motor and the contacts
// (Coulomb friction: it slows the roll, never reverses it).
class RollingResistance final : public btTypedConstraint {
 public:
  explicit RollingResistance(btRigidBody& wheel) : btTypedConstraint(D6_CONSTRAINT_TYPE, wheel) {}
  void Set(const btVector3& axle, double max_impulse) {
    axle_ = axle;
    max_impulse_ = static_cast<btScalar>(max_impulse);
  }
  void getInfo1(btConstraintInfo1* info) override {
    info->m_numConstraintRows = max_impulse_ > 0 ? 1 : 0;
    info->nub = 0;
  }
  void getInfo2(btConstraintInfo2* info) override {
    for (int i = 0; i < 3; ++i) {
      info->m_J1angularAxis[i] = axle_[i];
      if (info->m_J2angularAxis) info->m_J2angularAxis[i] = -axle_[i];
    }
    info->m_constraintError[0] = 0;  // no roll
    info->m_lowerLimit[0] = -max_impulse_;
    info->m_upperLimit[0] = max_impulse_;
  }
  void setParam(int, btScalar, int) override {}
  btScalar getParam(int, int) const override { return 0; }

 private:
  btVector3 axle_{0, 1, 0};
  btScalar max_impulse_{0};
};

}  // namespace

struct Physics::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld dynamics{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btHeightfieldTerrainShape> terrain_shape;
  std::unique_ptr<btRigidBody> terrain;
  std::unique_ptr<btBoxShape> chassis_box;
  std::unique_ptr<btCompoundShape> chassis_shape;  // the box about the body's origin, the centre of mass
  double com_height{0};  // centre of mass above the box's centre (m)
  std::unique_ptr<btSphereShape> wheel_shape;
  std::unique_ptr<btDefaultMotionState> chassis_state;
  std::unique_ptr<btRigidBody> chassis;
  std::array<std::unique_ptr<btDefaultMotionState>, 4> wheel_states;
  std::array<std::unique_ptr<btRigidBody>, 4> wheels;
  std::array<std::unique_ptr<btHingeConstraint>, 4> hinges;
  std::array<std::unique_ptr<RollingResistance>, 4> rolling;
  // The world's solids near the trail: trunks, rocks, logs, the bridge.
  std::vector<std::unique_ptr<btCollisionShape>> solid_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> solids;
  double target_left{0}, target_right{0};  // wheel surface speeds (m/s)
  std::array<worlds::Surface, 4> surfaces{};
  std::array<double, 4> surface_s{-1, -1, -1, -1};  // last arc length found under each wheel
  double left{0}, right{0};                // after the acceleration ramp
  // Rolling resistance: each wheel's lever arm (c_rr times its radius, m)
  // on the normal force its contacts carried in the last step (N).
  std::array<double, 4> rolling_arm_m{};
  std::array<double, 4> normal_force_n{};
  std::array<double, 4> lateral_ratio{1, 1, 1, 1};

  Impl() : dispatcher(&config) {}
  ~Impl() {
    for (auto& h : hinges)
      if (h) dynamics.removeConstraint(h.get());
    for (auto& r : rolling)
      if (r) dynamics.removeConstraint(r.get());
    for (auto& w : wheels)
      if (w) dynamics.removeRigidBody(w.get());
    if (chassis) dynamics.removeRigidBody(chassis.get());
    if (terrain) dynamics.removeRigidBody(terrain.get());
    for (auto& o : solids) dynamics.removeCollisionObject(o.get());
  }
};

Physics::Physics(const worlds::World& world, const RobotSpec& robot, const Eigen::Vector2d& start,
                 double yaw, double rate_hz)
    : world_(world), impl_(std::make_unique<Impl>()), spec_(robot), dt_(1.0 / rate_hz) {
  spec_.Validate();
  if (!(rate_hz >= 50 && rate_hz <= 5000))
    throw std::invalid_argument("run.physics_rate_hz = " + std::to_string(rate_hz) +
                                " is invalid: must be in [50, 5000]");
  Impl& m = *impl_;
  m.dynamics.setGravity(btVector3(0, 0, -9.81f));
  m.dynamics.setForceUpdateAllAabbs(false);
  // The sequential-impulse solver's passes over the rows each step. With
  // Bullet's default 10 the motor and friction rows of a robot standing on
  // a slope are left unconverged, and what is left over slips every step:
  // commanded to stand on dirt, it crept 0.26 m in 10 s down a 10-degree
  // incline and 0.16 m across one (0.36 / 0.30 m at 20 degrees), the
  // creep Bullet vehicles are known for. 30 passes leave 2 cm (5 cm at 20
  // degrees) for ~7 us more a step (24 -> 31 us on a 250 m world, 33 -> 40
  // on 2 km); 100 would leave millimetres at about three times the cost.
  m.dynamics.getSolverInfo().m_numIterations = 30;

  // Terrain: Bullet centres a heightfield on its bounding box. It reads
  // the world's own heights (it keeps the pointer; the world outlives the
  // physics): a copy would be the largest thing in a long run's memory,
  // made again at every restart.
  const auto& hf = world.terrain();
  const float lo = hf.min_height(), hi = hf.max_height() + 1e-3f;
  m.terrain_shape = std::make_unique<btHeightfieldTerrainShape>(hf.nx(), hf.ny(), hf.data().data(),
                                                                lo, hi, 2, false);
  m.terrain_shape->setLocalScaling(btVector3(static_cast<btScalar>(hf.cell()),
                                             static_cast<btScalar>(hf.cell()), 1));
  m.terrain_shape->buildAccelerator();
  btTransform terrain_pose;
  terrain_pose.setIdentity();
  terrain_pose.setOrigin(btVector3(static_cast<btScalar>(hf.origin().x() + 0.5 * (hf.nx() - 1) * hf.cell()),
                                   static_cast<btScalar>(hf.origin().y() + 0.5 * (hf.ny() - 1) * hf.cell()),
                                   0.5f * (lo + hi)));
  m.terrain = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0, nullptr, m.terrain_shape.get()));
  m.terrain->setWorldTransform(terrain_pose);
  m.terrain->setFriction(1.0f);
  m.terrain->setRollingFriction(0.0f);
  m.dynamics.addRigidBody(m.terrain.get());

  // Solids within reach of the trail (the robot cannot go farther without
  // leaving it): upright and lying cylinders, boxes, spheres, yawed.
  {
    std::vector<int> near;
    for (double s = 0; s <= world.trail().length(); s += 4.0) {
      const std::vector<int> ids = world.SolidsNear(world.trail().PointAt(s), 12.0);
      near.insert(near.end(), ids.begin(), ids.end());
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (int id : near) {
      const worlds::Solid& solid = world.solids()[id];
      const Eigen::Vector3d& h = solid.half_extents;
      std::unique_ptr<btCollisionShape> shape;
      switch (solid.shape) {
        case worlds::Solid::Shape::kCylinderZ: shape = std::make_unique<btCylinderShapeZ>(ToBt(h)); break;
        case worlds::Solid::Shape::kCylinderX: shape = std::make_unique<btCylinderShapeX>(ToBt(h)); break;
        case worlds::Solid::Shape::kBox: shape = std::make_unique<btBoxShape>(ToBt(h)); break;
        case worlds::Solid::Shape::kSphere: shape = std::make_unique<btSphereShape>(static_cast<btScalar>(h.x())); break;
      }
      auto object = std::make_unique<btCollisionObject>();
      object->setCollisionShape(shape.get());
      object->setWorldTransform(
          btTransform(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(solid.yaw)), ToBt(solid.centre)));
      object->setFriction(0.8f);
      object->setUserIndex(id);
      // Static and asleep: Bullet then never recomputes its bounding box
      // (with thousands of trunks along a 2 km trail that is most of a step).
      object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
      object->setActivationState(ISLAND_SLEEPING);
      m.dynamics.addCollisionObject(object.get());
      m.solid_shapes.push_back(std::move(shape));
      m.solids.push_back(std::move(object));
    }
  }

  // Chassis, with its centre at axle height above the ground (or the deck)
  // at the start, tilted as the ground under its wheels is (placed level on
  // a slope, the downhill wheels would start in the air and the uphill ones
  // in the ground, and the contacts' push-out would kick it over).
  const double r = spec_.wheel_radius_m;
  const double hx = 0.5 * spec_.wheelbase_m, hy = 0.5 * spec_.track_m;
  const std::array<Eigen::Vector3d, 4> offsets = {Eigen::Vector3d(hx, hy, 0), Eigen::Vector3d(hx, -hy, 0),
                                                  Eigen::Vector3d(-hx, hy, 0), Eigen::Vector3d(-hx, -hy, 0)};
  const Eigen::Vector2d f0(std::cos(yaw), std::sin(yaw)), l0(-std::sin(yaw), std::cos(yaw));
  std::array<double, 4> ground_at{};
  for (int w = 0; w < 4; ++w) {
    const Eigen::Vector2d p = start + offsets[w].x() * f0 + offsets[w].y() * l0;
    ground_at[w] = world.SurfaceHeightAt(p.x(), p.y());
  }
  const Eigen::Vector3d forward = Eigen::Vector3d(2 * hx * f0.x(), 2 * hx * f0.y(),
                                                  0.5 * (ground_at[0] + ground_at[1] - ground_at[2] - ground_at[3]))
                                      .normalized();
  const Eigen::Vector3d leftward(2 * hy * l0.x(), 2 * hy * l0.y(), 0.5 * (ground_at[0] + ground_at[2] - ground_at[1] - ground_at[3]));
  const Eigen::Vector3d up = forward.cross(leftward).normalized();
  Eigen::Matrix3d R;
  R << forward, up.cross(forward), up;
  const double mean_ground = 0.25 * (ground_at[0] + ground_at[1] + ground_at[2] + ground_at[3]);
  Eigen::Vector3d centre = Eigen::Vector3d(start.x(), start.y(), mean_ground) + (r + 0.02) * up;
  // Every wheel clear of the ground under it (an uneven start).
  double lift = 0;
  for (int w = 0; w < 4; ++w) {
    const Eigen::Vector3d c = centre + R * offsets[w];
    lift = std::max(lift, world.SurfaceHeightAt(c.x(), c.y()) + r + 0.01 - c.z());
  }
  centre.z() += lift;
  const Eigen::Quaterniond qe(R);
  const btQuaternion q(static_cast<btScalar>(qe.x()), static_cast<btScalar>(qe.y()), static_cast<btScalar>(qe.z()),
                       static_cast<btScalar>(qe.w()));
  // Bullet's body origin is its centre of mass: the box's and the
  // payload's together, the box placed about it; the inertia of both about
  // it (each about its own centre, then the parallel-axis term).
  const double mc = spec_.chassis_mass_kg, mp = spec_.payload_mass_kg, mass = mc + mp;
  const double h = mp * spec_.payload_height_m / mass;
  m.com_height = h;
  const Eigen::Vector3d& size = spec_.chassis_size_m;
  constexpr double kPayloadCube = 0.4;  // m
  const double dp = spec_.payload_height_m - h;
  const Eigen::Vector3d inertia_about_com(
      mc / 12 * (size.y() * size.y() + size.z() * size.z()) + mc * h * h + mp * kPayloadCube * kPayloadCube / 6 + mp * dp * dp,
      mc / 12 * (size.x() * size.x() + size.z() * size.z()) + mc * h * h + mp * kPayloadCube * kPayloadCube / 6 + mp * dp * dp,
      mc / 12 * (size.x() * size.x() + size.y() * size.y()) + mp * kPayloadCube * kPayloadCube / 6);
  m.chassis_box = std::make_unique<btBoxShape>(ToBt(0.5 * size));
  m.chassis_shape = std::make_unique<btCompoundShape>();
  m.chassis_shape->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, static_cast<btScalar>(-h))),
                                 m.chassis_box.get());
  const btTransform body_pose(q, btTransform(q, ToBt(centre)) * btVector3(0, 0, static_cast<btScalar>(h)));
  m.chassis_state = std::make_unique<btDefaultMotionState>(body_pose);
  btRigidBody::btRigidBodyConstructionInfo chassis_info(static_cast<btScalar>(mass), m.chassis_state.get(),
                                                        m.chassis_shape.get(), ToBt(inertia_about_com));
  m.chassis = std::make_unique<btRigidBody>(chassis_info);
  m.chassis->setActivationState(DISABLE_DEACTIVATION);
  m.dynamics.addRigidBody(m.chassis.get());

  // Wheels: spheres on hinges about the chassis' y axis, FL, FR, RL, RR.
  m.wheel_shape = std::make_unique<btSphereShape>(static_cast<btScalar>(r));
  btVector3 wheel_inertia;
  m.wheel_shape->calculateLocalInertia(static_cast<btScalar>(spec_.wheel_mass_kg), wheel_inertia);
  const btTransform chassis_pose(q, ToBt(centre));
  for (int w = 0; w < 4; ++w) {
    const btVector3 p = chassis_pose * ToBt(offsets[w]);
    m.wheel_states[w] = std::make_unique<btDefaultMotionState>(btTransform(q, p));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(spec_.wheel_mass_kg),
                                                  m.wheel_states[w].get(), m.wheel_shape.get(),
                                                  wheel_inertia);
    info.m_friction = static_cast<btScalar>(spec_.wheel_friction);
    info.m_rollingFriction = 0.0f;  // RollingResistance instead
    m.wheels[w] = std::make_unique<btRigidBody>(info);
    m.wheels[w]->setActivationState(DISABLE_DEACTIVATION);
    m.dynamics.addRigidBody(m.wheels[w].get());
    const btVector3 axis(0, 1, 0);
    m.hinges[w] = std::make_unique<btHingeConstraint>(*m.chassis, *m.wheels[w],
                                                      ToBt(offsets[w] - Eigen::Vector3d(0, 0, h)),
                                                      btVector3(0, 0, 0), axis, axis);
    m.dynamics.addConstraint(m.hinges[w].get(), true);  // no chassis-wheel contacts
    m.rolling[w] = std::make_unique<RollingResistance>(*m.wheels[w]);
    m.dynamics.addConstraint(m.rolling[w].get());
  }
  for (int w = 0; w < 4; ++w) m.surfaces[w] = worlds::Surface::kDirt;
  UpdateWheelSurfaces();
}

void Physics::UpdateWheelSurfaces() {
  Impl& m = *impl_;
  for (int w = 0; w < 4; ++w) {
    const btVector3 c = m.wheels[w]->getWorldTransform().getOrigin();
    const worlds::Surface surface =
        world_.SurfaceAt(Eigen::Vector2d(c.x(), c.y()), m.surface_s[w], &m.surface_s[w]);
    m.surfaces[w] = surface;
    const worlds::SurfaceFriction f = worlds::FrictionOf(surface);
    // Bullet multiplies the two bodies' coefficients; the ground's are 1.
    m.wheels[w]->setFriction(static_cast<btScalar>(spec_.wheel_friction * f.mu));
    m.rolling_arm_m[w] = f.rolling * spec_.wheel_radius_m;
    // Sideways, soft ground resists more than it grips along the wheel (the
    // tyre, sunk in, pushes soil aside): friction scaled along the axle
    // (the wheel's local y, which its spin leaves in place). That ratio is
    // what sets a skid-steer's effective track in turns.
    m.lateral_ratio[w] = f.lateral;  // scaled by the slip angle each step
  }
}

std::array<worlds::Surface, 4> Physics::WheelSurfaces() const { return impl_->surfaces; }

Physics::~Physics() = default;

void Physics::SetCommand(double v_mps, double omega_radps) {
  const double half = 0.5 * spec_.track_m * spec_.skid_track_factor;
  SetWheelSpeeds(v_mps - omega_radps * half, v_mps + omega_radps * half);
}

void Physics::SetWheelSpeeds(double left_mps, double right_mps) {
  // Keep the ratio of the sides when the faster one exceeds the top speed.
  const double top = std::max(std::abs(left_mps), std::abs(right_mps));
  const double scale = top > spec_.max_speed_mps ? spec_.max_speed_mps / top : 1.0;
  impl_->target_left = left_mps * scale;
  impl_->target_right = right_mps * scale;
}

void Physics::Step() {
  Impl& m = *impl_;
  // Motor controller: ramp the wheel speeds within the acceleration limits,
  // then drive each hinge motor to its speed with at most the motor torque.
  m.left = RampTowards(m.left, m.target_left, spec_.max_accel_mps2 * dt_, spec_.max_decel_mps2 * dt_);
  m.right = RampTowards(m.right, m.target_right, spec_.max_accel_mps2 * dt_, spec_.max_decel_mps2 * dt_);
  const auto max_impulse = static_cast<btScalar>(spec_.max_wheel_torque_nm * dt_);
  for (int w = 0; w < 4; ++w) {
    const double surface = (w % 2 == 0) ? m.left : m.right;
    // A positive hinge rate about the chassis' +y axis rolls the wheel backwards.
    const auto rate = static_cast<btScalar>(-surface / spec_.wheel_radius_m);
    m.hinges[w]->enableAngularMotor(true, rate, max_impulse);
  }
  SetWheelContactLimits();
  m.dynamics.stepSimulation(static_cast<btScalar>(dt_), 0);
  MeasureWheelLoads();
  time_ += dt_;
  // What is under the wheels changes over decimetres: look every 10 steps.
  if (++steps_ % 10 == 0) UpdateWheelSurfaces();
}

void Physics::SetWheelContactLimits() {
  Impl& m = *impl_;
  const btMatrix3x3& basis = m.chassis->getWorldTransform().getBasis();
  const btVector3 forward = basis.getColumn(0), axle = basis.getColumn(1);
  for (int w = 0; w < 4; ++w) {
    m.rolling[w]->Set(axle, m.rolling_arm_m[w] * m.normal_force_n[w] * dt_);
    // A rolling tyre's side force grows with its slip angle and saturates
    // at the ground's Coulomb limit (Pacejka: rubber peaks at 4-8 degrees;
    // Wong: later on soft soil). Bullet's contact friction is Coulomb at
    // any slip, which makes a skid-steer slip as much in a gentle curve as
    // in a tight one (its achieved radius 1.4-1.5 times the commanded at
    // 6 m, against 1.1-1.2 at 0.75 m). So the side friction is scaled by
    // slip angle / saturation angle, never below 5 %; at a standstill the
    // angle is large and the tyre holds with its whole friction.
    const btVector3 v = m.wheels[w]->getLinearVelocity();
    const double slip_angle = std::atan2(std::abs(v.dot(axle)), std::abs(v.dot(forward)));
    const double side = std::clamp(slip_angle / spec_.cornering_saturation_rad, 0.05, 1.0);
    m.wheels[w]->setAnisotropicFriction(btVector3(1, static_cast<btScalar>(m.lateral_ratio[w] * side), 1),
                                        btCollisionObject::CF_ANISOTROPIC_FRICTION);
  }
}

void Physics::MeasureWheelLoads() {
  // The normal force on each wheel: its contacts' normal impulses over the
  // step, against the terrain or any solid (a deck, a rock).
  Impl& m = *impl_;
  m.normal_force_n.fill(0.0);
  const int n = m.dispatcher.getNumManifolds();
  for (int k = 0; k < n; ++k) {
    const btPersistentManifold* manifold = m.dispatcher.getManifoldByIndexInternal(k);
    for (int w = 0; w < 4; ++w) {
      const btCollisionObject* wheel = m.wheels[w].get();
      if (manifold->getBody0() != wheel && manifold->getBody1() != wheel) continue;
      for (int c = 0; c < manifold->getNumContacts(); ++c)
        m.normal_force_n[w] += manifold->getContactPoint(c).getAppliedImpulse() / dt_;
    }
  }
}

Eigen::Isometry3d Physics::VehiclePose() const {
  const btTransform& t = impl_->chassis->getWorldTransform();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  // The vehicle origin lies on the ground, one wheel radius below the axles
  // (the body's origin is the centre of mass, above them).
  X.translation() = ToEigen(t.getOrigin()) - (impl_->com_height + spec_.wheel_radius_m) * X.linear().col(2);
  return X;
}

std::optional<double> Physics::CastRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  const btVector3 a = ToBt(from), b = ToBt(to);
  // Only static objects: the terrain and the solids, not the robot's bodies.
  struct StaticOnly : btCollisionWorld::ClosestRayResultCallback {
    using ClosestRayResultCallback::ClosestRayResultCallback;
    bool needsCollision(btBroadphaseProxy* proxy) const override {
      const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
      return object->isStaticObject() && ClosestRayResultCallback::needsCollision(proxy);
    }
  } callback(a, b);
  impl_->dynamics.rayTest(a, b, callback);
  if (!callback.hasHit()) return std::nullopt;
  return callback.m_closestHitFraction * (to - from).norm();
}

std::optional<int> Physics::ChassisContact() const {
  const Impl& m = *impl_;
  const int n = m.dispatcher.getNumManifolds();
  for (int k = 0; k < n; ++k) {
    const btPersistentManifold* manifold = m.dispatcher.getManifoldByIndexInternal(k);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const btCollisionObject* other = a == m.chassis.get() ? b : b == m.chassis.get() ? a : nullptr;
    if (other && other != m.terrain.get()) {
      for (int c = 0; c < manifold->getNumContacts(); ++c)
        if (manifold->getContactPoint(c).getDistance() < 0.005f) return other->getUserIndex();
      continue;
    }
    // A wheel meeting a solid above half its radius cannot roll over it.
    for (const auto& wheel : m.wheels) {
      const btCollisionObject* w = wheel.get();
      other = a == w ? b : b == w ? a : nullptr;
      if (!other || other == m.terrain.get() || other == m.chassis.get()) continue;
      const btScalar bottom = w->getWorldTransform().getOrigin().z() - static_cast<btScalar>(spec_.wheel_radius_m);
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& pt = manifold->getContactPoint(c);
        const btVector3 on_wheel = a == w ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
        if (pt.getDistance() < 0.005f && on_wheel.z() - bottom > 0.5f * static_cast<btScalar>(spec_.wheel_radius_m))
          return other->getUserIndex();
      }
    }
  }
  return std::nullopt;
}

Eigen::Vector3d Physics::Velocity() const { return ToEigen(impl_->chassis->getLinearVelocity()); }

double Physics::YawRate() const { return impl_->chassis->getAngularVelocity().z(); }

std::array<double, 4> Physics::WheelAngles() const {
  std::array<double, 4> a{};
  for (int w = 0; w < 4; ++w) a[w] = -impl_->hinges[w]->getHingeAngle();
  return a;
}

}  // namespace trail::physics
