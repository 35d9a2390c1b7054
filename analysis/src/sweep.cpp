#include "hil/analysis/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hil::analysis {

int SweepRange::count() const { return static_cast<int>(std::floor((stop - start) / step + 1e-9)) + 1; }
double SweepRange::value(int i) const { return start + i * step; }

std::string sweep_base(const std::string& family) {
  if (family == "hexarotor") return "tilt-hex";
  if (family == "tilted_multirotor") return "tilted-quad";
  if (family == "dual_tilt_hexarotor") return "fast-hex";
  return "";
}

SweepRange parse_sweep(const std::string& spec) {
  SweepRange s;
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw config::ConfigError("--sweep '" + spec + "': expected NAME=START:STOP:STEP, e.g. beta=-60:60:5");
  s.name = spec.substr(0, eq);
  std::string range = spec.substr(eq + 1);
  std::replace(range.begin(), range.end(), ':', ' ');
  std::istringstream in(range);
  std::string rest;
  if (!(in >> s.start >> s.stop >> s.step) || (in >> rest)) {
    throw config::ConfigError("--sweep '" + spec + "': expected NAME=START:STOP:STEP with three numbers");
  }
  if (!(s.step > 0) || !std::isfinite(s.start) || !std::isfinite(s.stop) || s.stop < s.start) {
    throw config::ConfigError("--sweep '" + spec + "': need START <= STOP and STEP > 0");
  }
  if ((s.stop - s.start) / s.step > 10000) throw config::ConfigError("--sweep '" + spec + "': more than 10000 points");
  return s;
}

std::vector<SweepPoint> sweep_generator(config::AirframeFile file, const SweepRange& s) {
  std::vector<SweepPoint> points;
  for (int i = 0; i < s.count(); ++i) {
    SweepPoint p;
    p.value = s.value(i);
    config::set_generator_parameter(file, s.name, p.value);
    p.analysis = core::analyze_airframe(file.airframe, {}, false);
    for (const auto& lc : p.analysis.single_losses) p.robust_single_losses += lc.hover.statically_hoverable ? 1 : 0;
    points.push_back(std::move(p));
  }
  return points;
}

}  // namespace hil::analysis
