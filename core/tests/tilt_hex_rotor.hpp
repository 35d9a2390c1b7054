// The Tilt-Hex rotor of seed 000 Table I (airframes/tilt-hex.yaml): the one rotor the unit
// tests of the motor, the virtual ESC and the bridge share.
#pragma once

#include "hil/core/airframe.hpp"

namespace hil::core::testing {

inline Rotor tilt_hex_rotor() {
  Rotor r;
  r.c_f_Ns2 = 2.50821e-5;
  r.c_tau_Nms2 = 4.80263e-7;
  r.min_speed_radps = 100.53;
  r.max_speed_radps = 691.69;
  r.time_constant_s = 0.005;
  return r;
}

}  // namespace hil::core::testing
