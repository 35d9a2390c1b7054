// Real DDS between real processes on the loopback-only profile.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/latency.hpp"

using namespace std::chrono_literals;
using hil::dds::Delivery;

namespace {
// Each test process gets its own domain so parallel tests never cross-talk.
uint32_t test_domain() { return 100 + static_cast<uint32_t>(getpid() % 40); }  // 100-139; other tests use 140-199

}  // namespace

TEST(Dds, ParticipantRefusesBadDomain) { EXPECT_THROW(hil::dds::Participant(300, "x"), hil::dds::Error); }

// A child process answers every measurement; the parent measures the round trip.
TEST(Dds, CrossProcessRoundTrip) {
  const hil::dds::RoundTrip r = hil::dds::measure_round_trip(test_domain(), 300);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.rtt_us.size(), 299u);
  std::cout << "DDS round trip p50 " << r.rtt_us[r.rtt_us.size() / 2] << " us, p99 " << r.rtt_us[r.rtt_us.size() * 99 / 100]
            << " us\n";
}
