// `hil replay RUN --can [--iface IF] [--rate R] [--from S] [--to S]`: the recorded CAN frames
// put back on a bus (replay::load_bus_recording, send_recorded_frames; hil/replay/bus_replay.hpp).
#pragma once

#include <iosfwd>

#include "hil/replay/replay.hpp"

namespace hil::cli {

// Without SocketCAN on this kernel the command runs itself again in the vcan sandbox (after the
// log was found good). Prints what was sent on `out`. Exit status: 0 every frame sent, 2 bad
// input (named on `err`), 3 the interface could not be opened or a frame failed.
int run_bus_replay(const replay::ReplayOptions& o, std::ostream& out, std::ostream& err);

}  // namespace hil::cli
