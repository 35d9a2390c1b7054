// Tests that need something of the machine (network namespaces, which need root; Chromium; a
// second user account) skip where it is missing, and a skipped test is green in ctest. On a
// machine that has it all (CI: .ci/run sets HIL_REQUIRE_ALL_TESTS=1) a skip means that a
// test did not run: these switches turn such a skip into a failure that says why.
//   HIL_NETNS_REQUIRED=1        network (and mount) namespaces: multi-host, secure capture,
//                               the CAN segment's namespace, the "nothing left behind" checks
//   HIL_BROWSER_REQUIRED=1      Chromium and chromedriver: the WebDriver and live-view tests
//   HIL_SECOND_USER_REQUIRED=1  root, to make a second user: the second user's drill
//   HIL_REQUIRE_ALL_TESTS=1     all of the above
// (The SocketCAN bus tests skip on a kernel without CAN and run in the vcan sandbox instead,
// whose script sets HIL_SOCKETCAN_REQUIRED=1 there.)
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace hil::test {

inline bool env_is_1(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && std::string(v) == "1";
}

// Whether a missing environment of this kind is a failure (SWITCH or HIL_REQUIRE_ALL_TESTS).
inline bool required(const char* switch_name) { return env_is_1("HIL_REQUIRE_ALL_TESTS") || env_is_1(switch_name); }

}  // namespace hil::test

// In a test body (or SetUp): skips the test with WHY, or fails it when SWITCH is required.
#define HIL_SKIP_UNLESS_REQUIRED(SWITCH, WHY)                                                      \
  do {                                                                                             \
    if (::hil::test::required(SWITCH)) FAIL() << SWITCH "=1 (or HIL_REQUIRE_ALL_TESTS=1), but " << WHY; \
    GTEST_SKIP() << WHY;                                                                           \
  } while (false)
