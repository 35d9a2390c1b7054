#include "hil/config/loaded_run.hpp"

#include <utility>

namespace hil::config {

LoadedRun load_run(RunConfig rc) {
  AirframeFile af = load_airframe_file(rc.airframe_path);
  core::AirframeAnalysis analysis = core::analyze_airframe(af.airframe, {}, false);
  return {std::move(rc), std::move(af), std::move(analysis)};
}

}  // namespace hil::config
