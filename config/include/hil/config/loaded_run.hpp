// One run as its nodes are built from it: the run configuration, its airframe file and the
// airframe's analysis with every rotor working (the hover solution every node starts from,
// seed 000 Sec. IV), each read or solved once per process and handed to every node of it.
#pragma once

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/core/analysis.hpp"

namespace hil::config {

struct LoadedRun {
  RunConfig config;
  AirframeFile airframe;
  core::AirframeAnalysis analysis;  // no rotor failed
};

// Loads rc.airframe_path and analyses it. Throws ConfigError naming the airframe file.
LoadedRun load_run(RunConfig rc);

}  // namespace hil::config
