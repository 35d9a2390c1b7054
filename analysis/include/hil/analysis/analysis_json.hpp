// The actuation analysis of an airframe as JSON (`hil analyze --json`, the campaign's and the
// reproduction's records): ranks, coupling class, the hoverability conditions of seed 000
// Def. 6, the hover input, the authority within the rotor limits, each rotor loss, F1 and F2.
#pragma once

#include <nlohmann/json.hpp>

#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"

namespace hil::analysis {

// The limit-aware prediction is made for a hover this high above the ground (the drills' 1 m).
inline constexpr double kHoverHeightM = 1.0;

// F1/F2 are those of the healthy rotors (failed rotors' columns out, as in seed 000's kG1,
// kG2); `pairs` adds every two-rotor loss.
nlohmann::json analysis_json(const config::AirframeFile& file, const core::AirframeAnalysis& r, bool pairs);

}  // namespace hil::analysis
