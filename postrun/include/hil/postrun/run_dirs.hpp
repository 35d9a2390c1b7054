// The run directories under a root (runs/ by default): what each is (time, kind, airframe,
// verdict, size) and which of them a prune would remove (`hil runs`, README "hil runs"). Only a
// directory that is recognisably a run is ever a candidate: one with the config.yaml that
// `hil fly`/`hil drill` write (holding `airframe_path`), or a campaign's campaign.yaml; a
// run whose log a recorder still holds (its flock) is "running" and never removed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hil::postrun {

struct RunDir {
  std::string path;     // the directory
  std::string name;     // its file name
  std::int64_t time_s;  // start: the mtime of its config.yaml / campaign.yaml (Unix seconds)
  std::string kind;     // "drill", "fly", "campaign", "replay", "reproduce"
  std::string airframe;  // stem of the airframe file ("" for a campaign)
  std::string verdict;   // drill: report.json's verdict; campaign: "N disagree" / "all agree"; fly: "flown"; "" unknown
  std::uint64_t bytes = 0;  // every regular file below it
  bool running = false;     // a recorder holds its run.hlog (or a drill's of a campaign)
};

struct RunScan {
  std::vector<RunDir> runs;            // newest first
  std::vector<std::string> not_runs;   // entries of the root that are not runs (left alone)
};

// Throws std::runtime_error naming the root when it cannot be listed.
RunScan scan_runs(const std::string& root);

// What to keep: the `keep_newest` newest runs, and every run younger than `older_than_days`.
struct PruneRule {
  std::optional<std::size_t> keep_newest;
  std::optional<double> older_than_days;
};

// The runs the rule removes (never a running one), given `now_s` (Unix seconds). An empty
// rule removes nothing.
std::vector<const RunDir*> select_prune(const RunScan& scan, const PruneRule& rule, std::int64_t now_s);

// Removes one run directory (after checking again that it is a run and not running); "" or why not.
std::string remove_run(const RunDir& run);

}  // namespace hil::postrun
