// Generator sweeps (`hil analyze --family F --sweep NAME=A:B:S`, the campaign's atlas): one
// parameter of a family's generator (seed 000 eqs. 31-33, seed 001, seed 003) stepped over a
// range, the actuation analysis of each member.
#pragma once

#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"

namespace hil::analysis {

// A generator sweep, NAME=START:STOP:STEP (hil analyze, hil campaign).
struct SweepRange {
  std::string name;
  double start = 0, stop = 0, step = 0;
  int count() const;         // the values start, start + step, ... up to stop
  double value(int i) const;
};
SweepRange parse_sweep(const std::string& spec);  // throws config::ConfigError
// The shipped member of `family` a sweep starts from (tilt-hex, tilted-quad, fast-hex); "" unknown.
std::string sweep_base(const std::string& family);


struct SweepPoint {
  double value = 0.0;
  core::AirframeAnalysis analysis;
  int robust_single_losses = 0;  // single rotor losses after which it still hovers statically
};
// Every member of the sweep, from `file` (a generator airframe of the family) with the swept
// parameter set to each value.
std::vector<SweepPoint> sweep_generator(config::AirframeFile file, const SweepRange& s);

}  // namespace hil::analysis
