// Rotor-loss detection and HC/FC switching (seed 000 Sec. VI) in closed loop with the shared
// motor model and a rigid body integrated here (semi-implicit Euler of eqs. 9-10).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hil/core/failsafe.hpp"
#include "hil/core/geometry.hpp"

using namespace hil::core;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Airframe hexarotor(double alpha_deg, double beta_deg, double gamma_deg) {
  Airframe af;
  af.name = "hex";
  af.mass_kg = 1.8;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  af.rotors = make_hexarotor({alpha_deg * kDeg, beta_deg * kDeg, gamma_deg * kDeg, 0.3726, 0, SpinDirection::kCw},
                             {2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005});
  return af;
}

void integrate(const Airframe& af, const std::vector<MotorModel>& motors, double dt, MeasuredState& x) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
  for (int i = 0; i < af.n_rotors(); ++i) {
    const Rotor& r = af.rotors[static_cast<size_t>(i)];
    const double w = motors[static_cast<size_t>(i)].effective_speed_radps();
    f += r.c_f_Ns2 * w * w * r.z_B;
    tau += (r.c_f_Ns2 * r.p_B_m.cross(r.z_B) - spin_sign(r.spin) * r.c_tau_Nms2 * r.z_B) * w * w;
  }
  const Eigen::Vector3d w = x.omega_B_radps;
  x.v_W_mps += dt * (x.R_WB * f / af.mass_kg - af.gravity_mps2 * Eigen::Vector3d::UnitZ());
  x.p_W_m += dt * x.v_W_mps;
  x.omega_B_radps += dt * af.J_B_kgm2.inverse() * (tau - w.cross(af.J_B_kgm2 * w));
  const Eigen::Vector3d dw = x.omega_B_radps * dt;
  if (dw.norm() > 0) x.R_WB = x.R_WB * Eigen::AngleAxisd(dw.norm(), dw.normalized()).toRotationMatrix();
}

struct Drill {
  std::vector<FailsafeEvent> events;
  MeasuredState final_state;
  FailsafeMode final_mode = FailsafeMode::kNominal;
  double peak_error_m = 0.0;
};

// Hover at [0, 0, 1]; `fault(t, motors, report)` injects faults; telemetry = motor outputs.
template <class Fault>
Drill fly(const Airframe& af, const FailsafeConfig& fc, double duration_s, Fault fault) {
  ControllerConfig cc;
  cc.gains = default_gains(af);
  FailsafeController ctl(af, cc, fc);
  std::vector<MotorModel> motors;
  MotorConfig mc;
  mc.quantization_bits = 0;
  mc.noise_std_at_max_speed_radps = 0;
  const AirframeAnalysis a = analyze_airframe(af, {}, false);
  for (int i = 0; i < af.n_rotors(); ++i) {
    motors.emplace_back(af.rotors[static_cast<size_t>(i)], mc);
    motors.back().reset(a.hover_input.speed_radps[i]);
  }
  MeasuredState x;
  x.p_W_m = {0, 0, 1};
  ControllerReference ref;
  ref.p_W_m = {0, 0, 1};
  std::vector<RotorReport> tel(static_cast<size_t>(af.n_rotors()));
  ControllerOutput out;
  Drill d;
  const double dt = 0.002;
  for (int k = 0; k * dt < duration_s; ++k) {
    const double t = k * dt;
    for (int i = 0; i < af.n_rotors(); ++i) {
      tel[static_cast<size_t>(i)] = {motors[static_cast<size_t>(i)].output_speed_radps(),
                                     motor_failure_flags(motors[static_cast<size_t>(i)].state()), true, 0.0};
    }
    fault(t, motors, tel);
    ctl.update(t, x, ref, tel, dt, out);
    for (const FailsafeEvent& e : ctl.events()) d.events.push_back(e);
    ctl.clear_events();
    for (int i = 0; i < af.n_rotors(); ++i) motors[static_cast<size_t>(i)].command(out.omega_cmd_radps[i]);
    for (int s = 0; s < 4; ++s) {
      for (auto& m : motors) m.step(dt / 4);
      integrate(af, motors, dt / 4, x);
    }
    d.peak_error_m = std::max(d.peak_error_m, (x.p_W_m - ref.p_W_m).norm());
  }
  d.final_state = x;
  d.final_mode = ctl.mode();
  return d;
}

const FailsafeEvent* find(const Drill& d, FailsafeEvent::Kind k) {
  for (const auto& e : d.events) {
    if (e.kind == k) return &e;
  }
  return nullptr;
}
}  // namespace

TEST(Failsafe, OppositeRotorOfAHexarotor) {
  const Airframe af = hexarotor(35, 25, 0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(opposite_rotor(af, i), (i + 3) % 6);
}

TEST(Failsafe, TiltHexDetectsTheFlagWithinTenMsAndRecoversOnTheRemainingRotors) {
  FailsafeConfig fc;
  fc.stop_opposite = StopOpposite::kAlways;  // as the Tilt-Hex experiments
  const Drill d = fly(hexarotor(35, 25, 0), fc, 12.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 2.0) < 1e-9) m[0].fail();
  });
  const FailsafeEvent* det = find(d, FailsafeEvent::Kind::kLossDetected);
  ASSERT_NE(det, nullptr);
  EXPECT_EQ(det->rotor, 0);
  EXPECT_LE(det->t_s - 2.0, 0.010 + 1e-9);  // flags polled every 10 ms
  const FailsafeEvent* sw = find(d, FailsafeEvent::Kind::kSwitchedToFailed);
  ASSERT_NE(sw, nullptr);
  EXPECT_EQ(sw->mask, 0b001001u);  // rotor 1 and its opposite, rotor 4
  EXPECT_EQ(d.final_mode, FailsafeMode::kFailed);
  EXPECT_LT(d.peak_error_m, 0.3);  // the stopped opposite rotor spins down with the failed one
  EXPECT_LT((d.final_state.p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(d.final_state.omega_B_radps.norm(), 0.05);
}

TEST(Failsafe, RestoredRotorsRestartAndTheHealthyControllerReturnsToTheReference) {
  FailsafeConfig fc;
  fc.stop_opposite = StopOpposite::kAlways;
  const Drill d = fly(hexarotor(35, 25, 0), fc, 20.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 2.0) < 1e-9) m[0].fail();
    if (std::abs(t - 10.0) < 1e-9) m[0].restore();
  });
  const FailsafeEvent* back = find(d, FailsafeEvent::Kind::kSwitchedToHealthy);
  ASSERT_NE(back, nullptr);
  EXPECT_GT(back->t_s, 10.0);
  EXPECT_LT(back->t_s, 11.0);
  EXPECT_EQ(d.final_mode, FailsafeMode::kNominal);
  // Back in full pose: level attitude and the reference position.
  EXPECT_LT((d.final_state.p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(d.final_state.R_WB).angle(), 0.01);
}

// An ESC restarted by RestartNode: stopped, reporting INITIALIZING for 500 ms while it
// ignores commands. That flag is a loss at once (as a failure flag: within the 10 ms poll;
// by the speed mismatch alone it took 112 ms and cost 2.2 m), and the rotor is restarted only
// once the ESC is past its initialisation (restarting at once, the opposite rotor spun up
// while the restarted one could not follow, and the HIL drill was lost).
TEST(Failsafe, AnInitialisingEscIsNotRestartedBeforeItObeys) {
  FailsafeConfig fc;
  fc.stop_opposite = StopOpposite::kAlways;
  const Drill d = fly(hexarotor(35, 25, 0), fc, 8.0, [](double t, std::vector<MotorModel>& m, auto& tel) {
    if (t >= 2.0 && t < 2.5) {
      m[0].reset(0.0);  // commands ignored: the motor stays stopped
      tel[0].omega_radps = 0.0;
      tel[0].flags |= esc_flags::kInitializing;
    }
  });
  const FailsafeEvent* det = find(d, FailsafeEvent::Kind::kLossDetected);
  ASSERT_NE(det, nullptr);
  EXPECT_EQ(det->rotor, 0);
  EXPECT_LE(det->t_s - 2.0, 0.010 + 1e-9);
  EXPECT_STREQ(det->reason, "ESC restarting: commands ignored while it initialises");
  const FailsafeEvent* restarting = find(d, FailsafeEvent::Kind::kRestarting);
  ASSERT_NE(restarting, nullptr);
  EXPECT_GE(restarting->t_s, 2.5);
  EXPECT_LT(restarting->t_s, 2.6);
  EXPECT_NE(find(d, FailsafeEvent::Kind::kSwitchedToHealthy), nullptr);
  EXPECT_EQ(d.final_mode, FailsafeMode::kNominal);
  EXPECT_LT(d.peak_error_m, 0.5);
}

TEST(Failsafe, SilentTelemetryAndSpeedMismatchAreLosses) {
  FailsafeConfig fc;
  fc.stop_opposite = StopOpposite::kNever;
  const Drill silent = fly(hexarotor(35, 25, 0), fc, 3.0, [](double t, std::vector<MotorModel>& m, auto& tel) {
    if (t >= 1.0) {
      tel[2].online = false;
      tel[2].status_age_s = t - 1.0;
      m[2].command(0.0);
    }
  });
  const FailsafeEvent* det = find(silent, FailsafeEvent::Kind::kLossDetected);
  ASSERT_NE(det, nullptr);
  EXPECT_EQ(det->rotor, 2);
  EXPECT_STREQ(det->reason, "ESC telemetry silent");
  // A rotor that stops following its command without raising a flag.
  const Drill mismatch = fly(hexarotor(35, 25, 0), fc, 3.0, [](double t, std::vector<MotorModel>& m, auto& tel) {
    if (std::abs(t - 1.0) < 1e-9) m[1].degrade(0.0);
    if (t >= 1.0) tel[1].flags = 0;
    if (t >= 1.0) tel[1].omega_radps = 0.0;
  });
  det = find(mismatch, FailsafeEvent::Kind::kLossDetected);
  ASSERT_NE(det, nullptr);
  EXPECT_EQ(det->rotor, 1);
  EXPECT_STREQ(det->reason, "commanded and measured speed differ");
  EXPECT_GE(det->t_s - 1.0, fc.mismatch_hold_s - 1e-9);
  EXPECT_LT(det->t_s - 1.0, fc.mismatch_hold_s + 0.03);
}

// A controller restarted after a process kill finds the rotors stopped by the ESCs' command
// timeout, and its first commands may take a while to reach them: stopped rotors it has
// never seen follow a command are not lost. Once they follow, a mismatch is judged again.
TEST(Failsafe, RotorsThatNeverFollowedThisControllerAreNotJudgedByMismatch) {
  FailsafeConfig fc;
  fc.stop_opposite = StopOpposite::kNever;
  const Drill d = fly(hexarotor(35, 25, 0), fc, 2.0, [&](double t, std::vector<MotorModel>& m, auto& tel) {
    if (t < 0.3) {
      for (auto& r : tel) r.omega_radps = 0.0;  // three times the hold time at zero
    }
    if (std::abs(t - 1.0) < 1e-9) m[1].degrade(0.0);
    if (t >= 1.0) tel[1].flags = 0;
    if (t >= 1.0) tel[1].omega_radps = 0.0;
  });
  std::vector<const FailsafeEvent*> losses;
  for (const FailsafeEvent& e : d.events) {
    if (e.kind == FailsafeEvent::Kind::kLossDetected) losses.push_back(&e);
  }
  ASSERT_EQ(losses.size(), 1u);
  EXPECT_EQ(losses[0]->rotor, 1);
  EXPECT_STREQ(losses[0]->reason, "commanded and measured speed differ");
  EXPECT_GE(losses[0]->t_s - 1.0, fc.mismatch_hold_s - 1e-9);
}

TEST(Failsafe, StarHexHasNoStaticHoverAfterALossAndDescends) {
  const Drill d = fly(hexarotor(0, 0, 0), FailsafeConfig{}, 3.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 1.0) < 1e-9) m[0].fail();
  });
  ASSERT_NE(find(d, FailsafeEvent::Kind::kNoStaticHover), nullptr);
  EXPECT_EQ(d.final_mode, FailsafeMode::kNoStaticHover);
}

TEST(Failsafe, AutoPolicyStopsTheOppositeRotorOnlyWhenThatHoversWithMoreMargin) {
  const Airframe tilt_hex = hexarotor(35, 25, 0);
  const std::uint32_t m = disabled_rotors(tilt_hex, 1u, StopOpposite::kAuto);
  const double single = analyze_airframe(tilt_hex, {0}, false).hover.hover_margin;
  const double pair = analyze_airframe(tilt_hex, {0, 3}, false).hover.hover_margin;
  EXPECT_EQ(m, pair > single ? 0b001001u : 0b000001u);
  EXPECT_EQ(disabled_rotors(tilt_hex, 1u, StopOpposite::kNever), 1u);
}

// Issue 13: two rotors failing in the same tick. The stop-opposite policy decides on the pair:
// stopping the opposite of each (rotors 3 and 4 too) would leave two rotors, whose two F2
// columns cannot span the three moments (rank F2 <= 2 < 3, eq. 11), while rotors 2-5 hover
// (Def. 6). The FC flies on rotors 2-5 and recovers (it used to descend: no static hover).
TEST(Failsafe, TiltHexAdjacentPairLossKeepsTheFourOtherRotorsAndRecovers) {
  FailsafeConfig fc;  // stop_opposite: auto
  const Drill d = fly(hexarotor(35, 25, 0), fc, 8.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 2.0) < 1e-9) {
      m[0].fail();
      m[5].fail();
    }
  });
  EXPECT_EQ(find(d, FailsafeEvent::Kind::kNoStaticHover), nullptr);
  const FailsafeEvent* sw = find(d, FailsafeEvent::Kind::kSwitchedToFailed);
  ASSERT_NE(sw, nullptr);
  EXPECT_EQ(sw->mask, 0b100001u);  // rotors 1 and 6 only
  EXPECT_EQ(d.final_mode, FailsafeMode::kFailed);
  EXPECT_LT((d.final_state.p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(d.final_state.omega_B_radps.norm(), 0.05);
}

// Issue 13: the limit-respecting allocation (limit_allocator.hpp) on the same losses, the rotors
// within their limits by construction.
TEST(Failsafe, LimitsAllocationRecoversTheTiltHexAdjacentPairAndASingleLoss) {
  FailsafeConfig fc;
  fc.allocation = AllocationMethod::kLimits;
  const Drill pair = fly(hexarotor(35, 25, 0), fc, 8.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 2.0) < 1e-9) {
      m[0].fail();
      m[5].fail();
    }
  });
  EXPECT_EQ(find(pair, FailsafeEvent::Kind::kNoStaticHover), nullptr);
  EXPECT_EQ(pair.final_mode, FailsafeMode::kFailed);
  EXPECT_LT((pair.final_state.p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(pair.final_state.omega_B_radps.norm(), 0.05);
  EXPECT_LT(pair.peak_error_m, 0.5);  // 0.29 m, as the thesis' mapper: on 4 rotors the two coincide
  const Drill single = fly(hexarotor(35, 25, 0), fc, 8.0, [](double t, std::vector<MotorModel>& m, auto&) {
    if (std::abs(t - 2.0) < 1e-9) m[0].fail();
  });
  EXPECT_EQ(single.final_mode, FailsafeMode::kFailed);
  EXPECT_LT((single.final_state.p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.1);
  EXPECT_LT(single.final_state.omega_B_radps.norm(), 0.05);
}
