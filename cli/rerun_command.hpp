// `hil replay RUN --rerun [--set KEY=VALUE]`: the run flown again from what its log carries
// and compared (replay::load_rerun ... compare_rerun, hil/replay/rerun.hpp), in a run
// directory of its own.
#pragma once

#include <iosfwd>

#include "hil/replay/replay.hpp"

namespace hil::cli {

// Prints `identical` or the first divergence, then the new run directory, on `out`; what was
// compared on `err`. Exit status: 0 identical (or a what-if, which is expected to diverge),
// 1 a divergence, 2 bad input (named on `err`), 3 the re-run or its log failed, 130
// interrupted.
int run_rerun(const replay::ReplayOptions& o, std::ostream& out, std::ostream& err);

}  // namespace hil::cli
