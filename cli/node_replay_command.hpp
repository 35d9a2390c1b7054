// `hil replay RUN --node controller|plant`: one node replayed against its recorded inputs
// (replay::replay_node_log), its report written to a run directory of its own.
#pragma once

#include <iosfwd>

#include "hil/replay/replay.hpp"

namespace hil::cli {

// Exit status: 0 identical (or a what-if / real-time run that differs), 1 an unexpected
// divergence, 2 bad input or nothing compared (named on `err` or in the notes), 3 the report
// could not be written.
int run_node_replay(const replay::ReplayOptions& o, std::ostream& out, std::ostream& err);

}  // namespace hil::cli
