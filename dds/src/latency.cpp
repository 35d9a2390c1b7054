#include "hil/dds/latency.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "RotorCommandPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "hil/dds/dds.hpp"

namespace hil::dds {

namespace {
using namespace std::chrono_literals;

// Child: answers every measurement with a command of the same seq, like the controller.
int echo(std::uint32_t domain_id, int samples) {
  Participant p(domain_id, "echo", std::chrono::nanoseconds::zero(), std::nullopt, Pace::kLockstep);
  Reader<msg::StateMeasurementPubSubType> in(p, "bench/measurement", Delivery::kEverySample);
  Writer<msg::RotorCommandPubSubType> out(p, "bench/command", Delivery::kEverySample);
  for (int i = 0; i < 1000 && (out.matched_readers() < 1 || in.matched_writers() < 1); ++i) std::this_thread::sleep_for(10ms);
  msg::StateMeasurement m;
  msg::RotorCommand c;
  c.omega_cmd_radps().resize(6);
  int answered = 0;
  while (answered < samples && in.wait(5s)) {
    while (in.take(m)) {
      c.seq(m.seq());
      out.write(c);
      ++answered;
    }
  }
  out.wait_acknowledged(2s);
  return 0;
}
}  // namespace

RoundTrip measure_round_trip(std::uint32_t domain_id, int samples) {
  RoundTrip r;
  const pid_t child = fork();
  if (child < 0) {
    r.error = "fork failed";
    return r;
  }
  if (child == 0) _exit(echo(domain_id, samples + 50));
  {
    Participant p(domain_id, "ping", std::chrono::nanoseconds::zero(), std::nullopt, Pace::kLockstep);
    Writer<msg::StateMeasurementPubSubType> out(p, "bench/measurement", Delivery::kEverySample);
    Reader<msg::RotorCommandPubSubType> in(p, "bench/command", Delivery::kEverySample);
    for (int i = 0; i < 1000 && (out.matched_readers() < 1 || in.matched_writers() < 1); ++i) std::this_thread::sleep_for(10ms);
    msg::StateMeasurement m;
    msg::RotorCommand c;
    for (int k = 0; k < samples && r.error.empty(); ++k) {
      m.seq(static_cast<std::uint32_t>(k));
      const auto t0 = std::chrono::steady_clock::now();
      out.write(m);
      // The first sample may precede the far side's match (volatile): resend it.
      bool got = false;
      for (int retry = 0; !got && retry < 50; ++retry) {
        if (in.wait(k == 0 ? 200ms : 5s)) {
          while (in.take(c)) got |= c.seq() == static_cast<std::uint32_t>(k);
        } else if (k == 0) {
          out.write(m);
        } else {
          break;
        }
      }
      if (!got) r.error = "no answer to sample " + std::to_string(k);
      if (k > 0) r.rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  std::sort(r.rtt_us.begin(), r.rtt_us.end());
  return r;
}

}  // namespace hil::dds
