// The physics plant: one Bullet rigid body driven by the rotor speeds actually produced
// (after the motor model: MotorModel in SIL, the virtual ESCs in HIL), seed 000 eqs. 9-10.
// Each substep at the physics rate applies the rotor thrusts c_f w_i^2 z_i at p_i and the
// drag torques -k_i c_tau w_i^2 z_i (world frame), gravity and the gyroscopic term
// -omega x J omega, then advances Bullet by exactly one fixed step. A static plane at the
// ground height stops a vehicle that cannot hover. Bullet (double precision) runs
// single-threaded with a fixed step: the same inputs give bit-identical states.
//
// Integration. Bullet's step is semi-implicit Euler (v += h a(x_n); x += h v), first order:
// it leaves a position error of about h/2 times the velocity change (8 mm after the 5 s
// validation manoeuvre at 2 kHz). Read with half-step velocities the same step is the
// second-order leapfrog (Stoermer-Verlet) scheme, so in flight the plant uses it that way:
//   - Bullet's velocities are v(t_n - h/2), omega(t_n - h/2); the first kick after reset()
//     (or after ground contact) is a half kick;
//   - the kick at t_n weights the input of the half substep before t_n and of the one after
//     it (the rotor speeds are a zero-order hold, so a change at t_n acts only after t_n);
//   - gravity is applied by the plant with the same weights (world gravity off for the body);
//   - -omega x J omega is applied explicitly at the synchronised omega(t_n) (Bullet's
//     implicit body-frame gyroscopic impulse, BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY, is
//     first order: 1 mm / 2.8e-5 rad instead of 0.5 um / 4e-8 rad in the validation);
//   - state() adds the last half step of eqs. 9-10 to return v(t_n), omega(t_n).
// In ground contact (a contact point within ground_contact_distance_m after the last
// substep) Bullet's own scheme is used unchanged: full kicks, the implicit gyroscopic impulse,
// and its velocities reported as they are, so contacts behave as Bullet designed them.
//
// Frames: B is the airframe's body frame at the CoM; Bullet's body frame P is the principal
// frame of J_B (J_B = R_BP diag(J_P) R_BP^T, R_BP = I when J_B is diagonal). All conversions
// stay inside; the API speaks B only. Bullet types do not leak out of this header.
// step() never throws and allocates nothing itself (Bullet's internal arrays and contact pools
// grow during the first steps and are reused after); the constructor validates and may throw.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hil/core/airframe.hpp"
#include "hil/core/rigid_body.hpp"

namespace hil::plant {

struct BulletPlantConfig {
  double physics_rate_hz = 2000.0;  // fixed Bullet step 1 / rate; >= 1 kHz (twice the 500 Hz control rate or more)
  double ground_height_m = 0.0;     // static plane z = ground_height_m (W is z up)
  bool ground_enabled = true;
  core::RigidBodyState initial_state;  // default: at the origin, level, at rest
  // Collision shape (contact only; mass and inertia come from the airframe): a box about the
  // CoM plus a sphere at every rotor centre.
  Eigen::Vector3d hub_half_extents_B_m = Eigen::Vector3d(0.1, 0.1, 0.05);
  double rotor_guard_radius_m = 0.05;
  double friction = 0.8;     // body and ground
  double restitution = 0.0;  // body and ground: no bounce
  // Contact points closer than this count for on_ground().
  double ground_contact_distance_m = 1e-3;
};

class BulletPlant {
 public:
  // Throws std::invalid_argument naming the field and value for a bad airframe or config.
  BulletPlant(const core::Airframe& airframe, const BulletPlantConfig& config = {});
  ~BulletPlant();
  BulletPlant(const BulletPlant&) = delete;
  BulletPlant& operator=(const BulletPlant&) = delete;

  // Produced rotor speeds [rad/s], held until the next call. Entry i drives rotor i; a size
  // mismatch or a negative/non-finite entry is counted in invalid_inputs() (missing and bad
  // entries are 0).
  void set_rotor_speeds(std::span<const double> speeds_radps);

  // Advances by dt_s (rounded to ns) in fixed substeps; time not yet a whole substep is kept
  // for the next call, so any step sequence stays on the same substep grid.
  void step(double dt_s);
  void step_ns(std::int64_t dt_ns);

  core::RigidBodyState state() const;
  bool on_ground() const;  // a contact with the ground plane within ground_contact_distance_m

  // Restarts from a state at t = 0 (forces, pending time and contacts cleared).
  void reset(const core::RigidBodyState& state);

  std::int64_t time_ns() const { return substeps_ * substep_ns_; }
  double time_s() const { return 1e-9 * static_cast<double>(time_ns()); }
  std::int64_t substep_ns() const { return substep_ns_; }
  std::int64_t substeps() const { return substeps_; }
  std::uint64_t invalid_inputs() const { return invalid_inputs_; }
  const std::vector<double>& rotor_speeds_radps() const { return speeds_radps_; }
  // Rotation from Bullet's principal frame P to B (identity for a diagonal J_B).
  const Eigen::Matrix3d& R_BP() const { return R_BP_; }
  const core::Airframe& airframe() const { return airframe_; }
  const BulletPlantConfig& config() const { return config_; }

 private:
  struct Impl;
  void substep();

  core::Airframe airframe_;
  BulletPlantConfig config_;
  Eigen::Matrix3d R_BP_ = Eigen::Matrix3d::Identity();
  std::vector<double> speeds_radps_;
  std::vector<double> prev_speeds_radps_;  // input of the last substep
  bool staggered_ = false;                 // Bullet holds half-step velocities (in flight)
  bool in_contact_ = false;                // ground contact after the last substep
  std::int64_t substep_ns_ = 500'000;
  std::int64_t pending_ns_ = 0;
  std::int64_t substeps_ = 0;
  std::uint64_t invalid_inputs_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil::plant
