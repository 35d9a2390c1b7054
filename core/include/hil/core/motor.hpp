// Speed-controlled rotor (ESC + BLDC motor + propeller) of seed 000 Sec. VII, shared by the
// SIL plant and the virtual ESC processes:
//   1. the speed command is clamped to [w_min, w_max] (a command of exactly 0 stops the motor),
//   2. quantised to `quantization_bits` over [0, w_max] (10 bit: step w_max / 1023),
//   3. tracked by the first-order lag G(s) = 1 / (1 + T s), T = Rotor::time_constant_s,
//      discretised exactly: w += (1 - exp(-dt / T)) (w_sp - w),
//   4. loaded with speed-dependent Gaussian noise (Table III: std from 0 at rest to
//      0.32 Hz = 2.01 rad/s at w_max, linear in w) on the produced speed.
// Failure modes for the fault drills: fail() (rotor spins down, thrust halves every 0.1 s,
// Sec. VII item 3), degrade() (thrust efficiency), stuck() (speed frozen), restore().
// step() and command() neither allocate nor throw; bad commands are counted.
#pragma once

#include <cstdint>
#include <numbers>
#include <random>

#include "hil/core/airframe.hpp"

namespace hil::core {

struct MotorConfig {
  // Setpoint resolution over [0, w_max]: step = w_max / (2^bits - 1). 0 = no quantisation.
  int quantization_bits = 10;
  // Noise std on the produced speed at w_max (linear in w, 0 at rest). Table III: 0.32 Hz.
  double noise_std_at_max_speed_radps = 2.0 * std::numbers::pi * 0.32;
  // Thrust half-life of a failed rotor (Sec. VII item 3). u = w^2 halves every t_1/2, so the
  // speed halves every 2 t_1/2: w(t) = w0 2^(-t / (2 t_1/2)).
  double failure_thrust_half_life_s = 0.1;
};

// The seed 000 Sec. VII ESC for a given rotor: `quantization_bits` over [0, w_max] and
// Table III's speed noise scaled to the rotor's range. Table III gives 0.32 Hz for an ESC
// whose 10-bit steps are 0.12 Hz, i.e. a 123 Hz range: 0.26 % of the maximum speed (an
// absolute 2 rad/s would be a 5 % thrust bias on the thesis quad's 38.7 rad/s rotors).
MotorConfig seed000_motor_config(const Rotor& rotor, int quantization_bits, bool noise);

// The seed of rotor i's speed noise in a run: the same in the SIL plant and in the rotor's
// virtual ESC (HIL), so that both fly the same motors.
std::uint64_t motor_noise_seed(std::uint64_t run_seed, int rotor_index);

enum class MotorMode : std::uint8_t {
  kHealthy,  // tracks its (quantised) setpoint
  kFailed,   // spins down freely; commands are ignored
  kStuck,    // speed frozen at the value it had when stuck() was called
};
const char* to_string(MotorMode m);

struct MotorState {
  MotorMode mode = MotorMode::kHealthy;
  double setpoint_radps = 0.0;  // clamped and quantised command in effect
  double speed_radps = 0.0;     // noise-free rotor speed (the lag state)
  // Produced speed = speed_radps + noise (>= 0): what spins the propeller and what the ESC
  // reports in its telemetry.
  double output_speed_radps = 0.0;
  // Thrust efficiency in [0, 1] (degrade()): the rotor produces efficiency * c_f w^2.
  double thrust_efficiency = 1.0;
  std::uint32_t invalid_commands = 0;  // NaN/inf/negative commands (treated as 0)
};

// What a drill's rotor fault does to a motor (applied by whoever runs the motor model: the
// SIL plant, or the rotor's virtual ESC in HIL).
enum class MotorFaultKind : std::uint8_t { kFail, kDegrade, kStuck, kRestore };
struct MotorFault {
  MotorFaultKind kind = MotorFaultKind::kFail;
  double thrust_fraction = 1.0;  // kDegrade
};

class MotorModel {
 public:
  explicit MotorModel(const Rotor& rotor, const MotorConfig& config = {});

  // Speed command [rad/s]: exactly 0 = stop, otherwise clamped to [w_min, w_max] and
  // quantised. Ignored (but still validated and counted) while failed or stuck.
  void command(double speed_radps);

  // Advances the motor by dt_s. rng == nullptr (or a zero noise std) = noise-free. The
  // caller owns and seeds the engine, so a run is reproducible.
  void step(double dt_s, std::mt19937_64* rng = nullptr);

  void fail();                           // power lost: free spin-down (half-life above)
  void degrade(double thrust_fraction);  // thrust efficiency, clamped to [0, 1]
  void stuck();                          // speed frozen at the current value
  void restore();                        // healthy, efficiency 1, tracks the setpoint again
  void apply(const MotorFault& fault);   // one of the four above

  // Resets to rest (or to a given speed, e.g. hover at t = 0), healthy, setpoint = speed.
  void reset(double speed_radps = 0.0);

  const MotorState& state() const { return state_; }
  const Rotor& rotor() const { return rotor_; }
  const MotorConfig& config() const { return config_; }

  // Produced (noisy) speed: what the ESC reports.
  double output_speed_radps() const { return state_.output_speed_radps; }
  // The speed a healthy rotor would need to produce this rotor's thrust and drag:
  // sqrt(efficiency) * output, so that u = w^2 = efficiency * output^2. Feed the plant this.
  double effective_speed_radps() const;
  // Setpoint quantisation step [rad/s] (0 when quantisation is off).
  double quantization_step_radps() const { return quantum_radps_; }
  // The clamped and quantised setpoint for a command (the map of command(), no state change).
  double setpoint_for(double speed_radps) const;

 private:
  Rotor rotor_;
  MotorConfig config_;
  double quantum_radps_ = 0.0;
  MotorState state_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace hil::core
