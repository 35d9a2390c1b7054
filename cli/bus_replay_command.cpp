// `hil replay RUN --can` (docs/replay.md "Bus replay"): the options it takes, the sandbox, the
// interface, what is printed and the exit status. Reading and sending the frames is
// hil/replay/bus_replay.hpp.
#include "bus_replay_command.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <string>

#include "hil/dds/topics.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/replay/bus_replay.hpp"
#include "hil/replay/run_source.hpp"

namespace hil::cli {

namespace {

void print_sent(const replay::ReplayOptions& o, const replay::BusRecording& rec, const replay::BusReplayResult& r,
                const can::SocketCan& bus, std::ostream& out) {
  char rate_buf[32];
  std::snprintf(rate_buf, sizeof rate_buf, "%g", o.rate);
  char buf[200];
  std::snprintf(buf, sizeof buf, "recorded span %.3f s, sent in %.3f s", r.span_s, r.wall_s);
  out << "hil replay --can: " << rec.path << " on " << o.can_iface << ": " << r.sent << " frames sent, " << r.failed
      << " failed (" << bus.would_block() << " times the transmit queue was full, " << bus.tx_errors() << " errors"
      << (bus.tx_errors() > 0 ? ", last errno " + std::to_string(bus.last_errno()) : "") << "); " << buf << ", rate "
      << (o.rate == 0.0 ? std::string("0 (as fast as the bus takes them)") : std::string(rate_buf)) << "\n";
  out << "  " << rec.batches << " frame batches in the log";
  if (rec.undecodable > 0) out << ", " << rec.undecodable << " undecodable (their frames are not sent)";
  if (rec.outside_window > 0) out << ", " << rec.outside_window << " frames outside --from/--to";
  if (rec.frames_not_recorded > 0) out << "; the bridge could not record " << rec.frames_not_recorded << " frames of the run";
  out << "\n";
  replay::print_log_damage(rec.read, out);
}

}  // namespace

int run_bus_replay(const replay::ReplayOptions& o, std::ostream& out, std::ostream& err) {
  if (o.rate < 0.0) {
    err << "hil replay --can: --rate " << o.rate << ": must be >= 0 (0: as fast as the bus takes them)\n";
    return 2;
  }
  if (!o.topics.empty() || o.loop || o.domain >= 0) {
    err << "hil replay --can: --topics, --loop and --domain are for play on DDS; --can sends " << dds::topics::kCanFrames
        << " only, once\n";
    return 2;
  }
  // Bad input is reported before a sandbox boot; the sandboxed command reads the log again.
  replay::BusRecording rec;
  std::string error;
  if (!replay::load_bus_recording(o.run, o.from_s, o.to_s, rec, error)) {
    err << "hil replay --can: " << error << "\n";
    return 2;
  }
  if (launch::reexec_in_vcan_sandbox(o.argv, o.can_iface)) return 3;

  std::unique_ptr<can::SocketCan> bus;
  try {
    bus = std::make_unique<can::SocketCan>(o.can_iface);
  } catch (const can::SocketCanError& e) {
    err << "hil replay --can: " << e.what() << "\n";
    return 3;
  }
  if (!o.quiet) {
    err << "hil replay --can: sending " << rec.frames.size() << " frames of " << rec.path << " on " << o.can_iface
        << (std::getenv("HIL_SANDBOX") != nullptr ? " (in the user-mode-Linux vcan sandbox)" : "") << "\n";
  }
  const replay::BusReplayResult r = replay::send_recorded_frames(*bus, rec.frames, o.rate);
  print_sent(o, rec, r, *bus, out);
  return r.failed > 0 ? 3 : 0;
}

}  // namespace hil::cli
