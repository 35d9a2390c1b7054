#include "hil/plant/bullet_plant.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hil::plant {

namespace {

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion to_bt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Eigen::Quaterniond to_eigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }

[[noreturn]] void bad(const std::string& field, double value, const std::string& why) {
  std::ostringstream os;
  os << "BulletPlant: " << field << " = " << value << ": " << why;
  throw std::invalid_argument(os.str());
}

void check_finite_positive(const std::string& field, double v) {
  if (!std::isfinite(v) || v <= 0.0) bad(field, v, "must be finite and > 0");
}

// Clearance above the ground plane [m] beyond which the body cannot touch it within a
// substep: far more than Bullet's contact breaking threshold (0.02 m) and the shapes' margins.
constexpr btScalar kGroundClearance_m = 0.1;

// The dispatcher's near callback: the body-ground pair goes through Bullet's narrowphase
// (the compound's seven children against the plane: a third of a hover's physics) only from
// the first substep its bounding box comes within kGroundClearance_m of the plane, and then
// always. Before that the narrowphase would find no contact and leave only empty manifolds,
// which the solver and on_ground() ignore: the same motion, bit for bit.
void near_ground_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info) {
  if (pair.m_algorithm == nullptr) {
    for (const auto& [plane, other] : {std::pair{pair.m_pProxy0, pair.m_pProxy1}, std::pair{pair.m_pProxy1, pair.m_pProxy0}}) {
      const auto* object = static_cast<const btCollisionObject*>(plane->m_clientObject);
      if (object->getCollisionShape()->getShapeType() != STATIC_PLANE_PROXYTYPE) continue;
      const auto* shape = static_cast<const btStaticPlaneShape*>(object->getCollisionShape());
      // The plane z = constant (normal e3, identity transform: BulletPlant's ground).
      if (shape->getPlaneNormal() == btVector3(0, 0, 1) && object->getWorldTransform().getOrigin().isZero() &&
          other->m_aabbMin.z() > shape->getPlaneConstant() + kGroundClearance_m)
        return;
    }
  }
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

}  // namespace

struct BulletPlant::Impl {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};

  btCompoundShape body_shape{false};
  std::unique_ptr<btBoxShape> hub_shape;
  std::vector<std::unique_ptr<btSphereShape>> guard_shapes;
  std::unique_ptr<btRigidBody> body;

  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;

  Eigen::Quaterniond q_BP = Eigen::Quaterniond::Identity();

  ~Impl() {
    if (ground) world.removeRigidBody(ground.get());
    if (body) world.removeRigidBody(body.get());
  }
};

BulletPlant::BulletPlant(const core::Airframe& airframe, const BulletPlantConfig& config)
    : airframe_(airframe), config_(config), impl_(std::make_unique<Impl>()) {
  // --- validation (construction may throw; step() never does) ---
  check_finite_positive("airframe.mass_kg", airframe_.mass_kg);
  if (!std::isfinite(airframe_.gravity_mps2)) bad("airframe.gravity_mps2", airframe_.gravity_mps2, "must be finite");
  if (!std::isfinite(config_.physics_rate_hz) || config_.physics_rate_hz < 1000.0)
    bad("physics_rate_hz", config_.physics_rate_hz, "must be >= 1000 (physics >= 1 kHz)");
  if (!std::isfinite(config_.ground_height_m)) bad("ground_height_m", config_.ground_height_m, "must be finite");
  check_finite_positive("hub_half_extents_B_m.x", config_.hub_half_extents_B_m.x());
  check_finite_positive("hub_half_extents_B_m.y", config_.hub_half_extents_B_m.y());
  check_finite_positive("hub_half_extents_B_m.z", config_.hub_half_extents_B_m.z());
  check_finite_positive("rotor_guard_radius_m", config_.rotor_guard_radius_m);
  const Eigen::Matrix3d& J = airframe_.J_B_kgm2;
  if (!J.allFinite() || (J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * J.cwiseAbs().maxCoeff())
    bad("airframe.J_B_kgm2(0,1)", J(0, 1), "inertia must be finite and symmetric");
  const double q_norm = config_.initial_state.q_WB.norm();
  if (!std::isfinite(q_norm) || q_norm < 1e-9) bad("initial_state.q_WB.norm", q_norm, "must be a non-zero quaternion");
  for (std::size_t i = 0; i < airframe_.rotors.size(); ++i) {
    const core::Rotor& r = airframe_.rotors[i];
    if (!r.p_B_m.allFinite() || !r.z_B.allFinite() || !std::isfinite(r.c_f_Ns2) || !std::isfinite(r.c_tau_Nms2))
      bad("airframe.rotors[" + std::to_string(i) + "]", r.c_f_Ns2, "non-finite rotor data");
  }

  // --- principal frame P of J_B: J_B = R_BP diag(J_P) R_BP^T ---
  Eigen::Vector3d J_P = J.diagonal();
  const Eigen::Matrix3d off = J - Eigen::Matrix3d(J.diagonal().asDiagonal());
  if (off.cwiseAbs().maxCoeff() > 0.0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
    R_BP_ = es.eigenvectors();
    if (R_BP_.determinant() < 0.0) R_BP_.col(2) = -R_BP_.col(2);  // a proper rotation
    J_P = es.eigenvalues();
  }
  if (!(J_P.minCoeff() > 0.0)) bad("airframe.J_B_kgm2 (smallest principal moment)", J_P.minCoeff(), "must be > 0");
  impl_->q_BP = Eigen::Quaterniond(R_BP_).normalized();

  substep_ns_ = std::max<std::int64_t>(1, std::llround(1e9 / config_.physics_rate_hz));
  speeds_radps_.assign(airframe_.rotors.size(), 0.0);
  prev_speeds_radps_.assign(airframe_.rotors.size(), 0.0);

  // --- world: gravity -g e3 (for reference; see below), single thread, fixed step ---
  Impl& m = *impl_;
  m.world.setGravity(btVector3(0, 0, -airframe_.gravity_mps2));
  m.dispatcher.setNearCallback(near_ground_callback);

  // --- body: compound collision shape, children placed in P ---
  const Eigen::Matrix3d R_PB = R_BP_.transpose();
  const Eigen::Quaterniond q_PB(R_PB);
  m.hub_shape = std::make_unique<btBoxShape>(to_bt(config_.hub_half_extents_B_m));
  m.body_shape.addChildShape(btTransform(to_bt(q_PB), btVector3(0, 0, 0)), m.hub_shape.get());
  for (const core::Rotor& r : airframe_.rotors) {
    m.guard_shapes.push_back(std::make_unique<btSphereShape>(config_.rotor_guard_radius_m));
    m.body_shape.addChildShape(btTransform(btQuaternion::getIdentity(), to_bt(R_PB * r.p_B_m)), m.guard_shapes.back().get());
  }
  btRigidBody::btRigidBodyConstructionInfo info(airframe_.mass_kg, nullptr, &m.body_shape, to_bt(J_P));
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  info.m_friction = config_.friction;
  info.m_restitution = config_.restitution;
  info.m_linearSleepingThreshold = 0.0;
  info.m_angularSleepingThreshold = 0.0;
  info.m_additionalDamping = false;
  m.body = std::make_unique<btRigidBody>(info);
  m.body->setActivationState(DISABLE_DEACTIVATION);
  // Gravity is applied by substep() (weighted like the rotor forces), so the body ignores the
  // world's; the gyroscopic flag is chosen per substep (explicit in flight, Bullet's implicit
  // body-frame impulse in contact).
  m.body->setFlags(BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY | BT_DISABLE_WORLD_GRAVITY);
  m.world.addRigidBody(m.body.get());
  m.body->setGravity(btVector3(0, 0, 0));

  if (config_.ground_enabled) {
    m.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), config_.ground_height_m);
    btRigidBody::btRigidBodyConstructionInfo ginfo(0.0, nullptr, m.ground_shape.get());
    ginfo.m_friction = config_.friction;
    ginfo.m_restitution = config_.restitution;
    m.ground = std::make_unique<btRigidBody>(ginfo);
    m.world.addRigidBody(m.ground.get());
  }
  reset(config_.initial_state);
}

BulletPlant::~BulletPlant() = default;

void BulletPlant::reset(const core::RigidBodyState& s) {
  Impl& m = *impl_;
  const Eigen::Quaterniond q_WB = s.q_WB.normalized();
  const Eigen::Quaterniond q_WP = (q_WB * m.q_BP).normalized();
  m.body->setCenterOfMassTransform(btTransform(to_bt(q_WP), to_bt(s.p_W_m)));
  m.body->setLinearVelocity(to_bt(s.v_W_mps));
  m.body->setAngularVelocity(to_bt(q_WB * s.omega_B_radps));  // Bullet: omega in W
  m.body->clearForces();
  m.body->setInterpolationWorldTransform(m.body->getCenterOfMassTransform());
  m.body->setInterpolationLinearVelocity(m.body->getLinearVelocity());
  m.body->setInterpolationAngularVelocity(m.body->getAngularVelocity());
  if (m.body->getBroadphaseHandle() != nullptr) {
    m.world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(m.body->getBroadphaseHandle(),
                                                                            m.world.getDispatcher());
  }
  m.world.updateSingleAabb(m.body.get());
  pending_ns_ = 0;
  substeps_ = 0;
  std::fill(prev_speeds_radps_.begin(), prev_speeds_radps_.end(), 0.0);
  staggered_ = false;
  in_contact_ = false;
}

void BulletPlant::set_rotor_speeds(std::span<const double> speeds_radps) {
  if (speeds_radps.size() != speeds_radps_.size()) ++invalid_inputs_;
  for (std::size_t i = 0; i < speeds_radps_.size(); ++i) {
    double w = i < speeds_radps.size() ? speeds_radps[i] : 0.0;
    if (!std::isfinite(w) || w < 0.0) {
      ++invalid_inputs_;
      w = 0.0;
    }
    speeds_radps_[i] = w;
  }
}

void BulletPlant::step(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return;
  step_ns(std::llround(dt_s * 1e9));
}

void BulletPlant::step_ns(std::int64_t dt_ns) {
  if (dt_ns <= 0) return;
  pending_ns_ += dt_ns;
  while (pending_ns_ >= substep_ns_) {
    substep();
    pending_ns_ -= substep_ns_;
  }
}

void BulletPlant::substep() {
  Impl& m = *impl_;
  btRigidBody& b = *m.body;
  const core::RigidBodyState x = state();  // synchronised state at t_n
  const Eigen::Matrix3d R_WB = x.q_WB.toRotationMatrix();
  // Kick weights (see the header): in flight the kick at t_n stands for the half step before
  // t_n (input of the previous substep, if Bullet holds half-step velocities) and the half
  // step after it (current input); in contact Bullet's own full-step kick is used.
  double w_prev = 0.0, w_cur = 1.0;
  if (!in_contact_) {
    w_prev = staggered_ ? 0.5 : 0.0;
    w_cur = 0.5;
    // eq. 10's -omega x J omega at the synchronised omega(t_n), explicit: second order.
    // (Bullet's implicit body-frame variant is first order; it is used in contact.)
    b.setFlags(BT_DISABLE_WORLD_GRAVITY);
    const Eigen::Vector3d& om = x.omega_B_radps;
    b.applyTorque(to_bt((w_prev + w_cur) * (R_WB * -om.cross(airframe_.J_B_kgm2 * om))));
  } else {
    b.setFlags(BT_DISABLE_WORLD_GRAVITY | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  }
  for (std::size_t i = 0; i < speeds_radps_.size(); ++i) {
    const core::Rotor& r = airframe_.rotors[i];
    const double u = w_prev * prev_speeds_radps_[i] * prev_speeds_radps_[i] + w_cur * speeds_radps_[i] * speeds_radps_[i];
    if (u == 0.0) continue;
    const Eigen::Vector3d z_W = R_WB * r.z_B;
    // eq. 4: thrust c_f u_i z_i at p_i (offset from the CoM, in W); Bullet adds p x f.
    b.applyForce(to_bt(r.c_f_Ns2 * u * z_W), to_bt(R_WB * r.p_B_m));
    // eq. 5: drag torque -k_i c_tau u_i z_i.
    b.applyTorque(to_bt(-core::spin_sign(r.spin) * r.c_tau_Nms2 * u * z_W));
  }
  // eq. 9: -m g e3 (applied here, not by the world, so that it is weighted like the rotors).
  b.applyCentralForce(btVector3(0, 0, -(w_prev + w_cur) * airframe_.mass_kg * airframe_.gravity_mps2));
  // Exactly one internal step of 1/rate; Bullet clears the applied forces afterwards.
  const btScalar h = 1e-9 * static_cast<btScalar>(substep_ns_);
  m.world.stepSimulation(h, 1, h);
  ++substeps_;
  std::copy(speeds_radps_.begin(), speeds_radps_.end(), prev_speeds_radps_.begin());
  in_contact_ = on_ground();
  staggered_ = !in_contact_;
}

core::RigidBodyState BulletPlant::state() const {
  const btRigidBody& b = *impl_->body;
  const btTransform& X_WP = b.getCenterOfMassTransform();
  core::RigidBodyState s;
  s.p_W_m = to_eigen(X_WP.getOrigin());
  s.v_W_mps = to_eigen(b.getLinearVelocity());
  s.q_WB = (to_eigen(X_WP.getRotation()) * impl_->q_BP.conjugate()).normalized();
  s.omega_B_radps = s.q_WB.conjugate() * to_eigen(b.getAngularVelocity());
  if (staggered_) {
    // Bullet holds v(t - h/2), omega(t - h/2): add the last half step of eqs. 9-10.
    const double h2 = 0.5e-9 * static_cast<double>(substep_ns_);
    const core::BodyWrench w = core::body_wrench(airframe_, prev_speeds_radps_);
    s.v_W_mps += h2 * (s.q_WB * w.f_B_N / airframe_.mass_kg - airframe_.gravity_mps2 * Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d& om = s.omega_B_radps;
    const Eigen::Matrix3d& J = airframe_.J_B_kgm2;
    s.omega_B_radps += h2 * (J.ldlt().solve(w.tau_B_Nm - om.cross(J * om)));
  }
  return s;
}

bool BulletPlant::on_ground() const {
  Impl& m = *impl_;  // Bullet's manifold accessors are not const; nothing is modified
  if (!m.ground) return false;
  btDispatcher& d = *m.world.getDispatcher();
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(i);
    const bool ours = (pm->getBody0() == m.body.get() && pm->getBody1() == m.ground.get()) ||
                      (pm->getBody0() == m.ground.get() && pm->getBody1() == m.body.get());
    if (!ours) continue;
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      if (pm->getContactPoint(c).getDistance() <= config_.ground_contact_distance_m) return true;
    }
  }
  return false;
}

}  // namespace hil::plant
