// What a recorded run holds for replay: the log, and the files the log carries (format 1.1
// ATTACHMENT records: the run configuration, the drill and airframe files, the seeds, the
// program version). A 1.0 log without them still plays; `missing` says what it cannot do.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "hil/logs/run_log_reader.hpp"

namespace hil::replay {

struct RunSource {
  std::string log_path;                          // RUN/run.hlog, or the file given
  std::map<std::string, std::string> attached;   // attachment name -> content (see logs/FORMAT.md)
  std::string missing;                           // what replay cannot do without, in words; "" if all there
  bool has(const std::string& name) const { return attached.count(name) != 0; }
};

// Opens RUN (a run directory or a .hlog file). Returns false with `error` naming the path
// when it is neither; a damaged log opens (its intact records replay).
bool open_run(const std::string& run, RunSource& out, std::string& error);

// What-if changes (`--set KEY=VALUE`, docs/replay.md) applied to the attached documents
// (run configuration, airframe, drill). False with `error` naming the key and the value
// when a key is unknown or the changed document does not validate.
bool apply_sets(const std::vector<std::string>& sets, RunSource& src, std::string& error);

// The replay summaries' damage lines: logs::print_damage, indented, and a damaged file header.
void print_log_damage(const logs::ReadStats& read, std::ostream& out);

}  // namespace hil::replay
