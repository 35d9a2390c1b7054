// `hil replay RUN`: options of the four replay modes (hil/replay/replay.hpp, docs/replay.md).
#pragma once

#include <CLI/CLI.hpp>

#include "hil/replay/replay.hpp"
#include "security_command.hpp"

namespace hil::cli {

void add_replay_command(CLI::App& app, replay::ReplayOptions& opts, SecureRun& secure);
// The log carries the airframe: a rerun does not read the airframes directory of today.
int run_replay(replay::ReplayOptions opts, const SecureRun& secure);

}  // namespace hil::cli
