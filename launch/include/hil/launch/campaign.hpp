// A campaign's matrix of drills (docs/drills.md), each with the analysis' predictions for
// the rotors the controller will have left, and running them, a few `hil drill` at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hil/config/campaign_file.hpp"
#include "hil/core/analysis.hpp"
#include "hil/launch/process.hpp"

namespace hil::launch {

struct CampaignDrill {
  std::string airframe_path, airframe;
  std::vector<int> failed;  // 0-based
  std::uint64_t seed = 1;
  std::string name, drill_path, run_dir;
  bool predicted_hoverable = false;                                      // Def. 6, with the rotors the controller will have left
  bool single_loss_hoverable = false;                                    // Table II: the failed rotors alone removed
  core::LimitVerdict limit_verdict = core::LimitVerdict::kNotHoverable;  // limit-aware, rotors left
  // Limit-aware with the failed rotors alone removed: what a controller that stops no other
  // rotor (another than ours, docs/controller.md) may still recover.
  core::LimitVerdict failed_only_limit_verdict = core::LimitVerdict::kNotHoverable;
  std::uint32_t disabled = 0;  // rotors off (failed, and stopped opposite ones), bit i = rotor i
};

// The matrix (airframes x failed rotors x seeds), each drill's file written into DIR/drills/
// and its run directory DIR/<name>. An error message (an airframe that cannot hover), or "".
// Throws config::ConfigError for an airframe file that does not load or a drill file that
// cannot be written.
std::string plan_campaign(const config::CampaignFile& c, const std::string& dir, std::vector<CampaignDrill>& drills);

// Runs `hil drill FILE --run-dir RUN --quiet DRILL_ARGS...` (this executable) for each drill,
// `parallel` at a time, its output in DIR/<name>.log; `on_done(i, child)` as drill i ends.
// An error message when a drill cannot be started, or "".
std::string run_campaign_drills(const std::vector<CampaignDrill>& drills, int parallel, const std::string& dir,
                                const std::vector<std::string>& drill_args,
                                const std::function<void(std::size_t, const Child&)>& on_done);

// The same, each drill in a child forked from this process without exec (the in-process
// lane: no process start, and the child has what this process computed already, e.g. the
// airframes' analyses, warm_analyses): the child runs `drill(i)` with its stdout and stderr
// in DIR/<name>.log and exits with its status. This process must have no other threads.
std::string fork_campaign_drills(const std::vector<CampaignDrill>& drills, int parallel, const std::string& dir,
                                 const std::function<int(std::size_t)>& drill,
                                 const std::function<void(std::size_t, const Child&)>& on_done);

// Computes the analyses the drills' nodes will ask for (analyze_airframe keeps them): the
// airframe whole, and the controller's prebuilt failsafe laws under `stop_opposite` (none: the
// airframe file's), so that forked drills start with them.
void warm_analyses(const std::vector<std::string>& airframe_paths, const std::optional<core::StopOpposite>& stop_opposite);

}  // namespace hil::launch
