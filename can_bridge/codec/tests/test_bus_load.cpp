// Worst-case CAN frame length (bus_load.hpp for the formula and its source).
#include <gtest/gtest.h>

#include "hil/can/bus_load.hpp"

namespace hil::can {
namespace {

TEST(BusLoad, FrameBits) {
  static_assert(extended_frame_bits_worst_case(8) == 157);  // 64 + 64 + floor(117 / 4)
  EXPECT_EQ(extended_frame_bits_worst_case(0), 77u);        // 64 + floor(53 / 4)
  EXPECT_EQ(extended_frame_bits_worst_case(1), 87u);
  EXPECT_EQ(extended_frame_bits_worst_case(7), 147u);
  EXPECT_EQ(extended_frame_bits_worst_case(12), 157u);     // classic CAN: clamped to 8
  EXPECT_EQ(extended_frame_bus_bits_worst_case(8), 160u);  // + 3-bit interframe space
  for (std::size_t n = 0; n <= 8; ++n) {
    EXPECT_EQ(extended_frame_bits_worst_case(n), 8 * n + 64 + (54 + 8 * n - 1) / 4);
  }
}

TEST(BusLoad, Meter) {
  BusLoadMeter m;
  Frame f;
  f.len = 8;
  for (int i = 0; i < 1000; ++i) m.add(f);
  EXPECT_EQ(m.frames(), 1000u);
  EXPECT_EQ(m.bits(), 160000u);
  EXPECT_DOUBLE_EQ(m.load_fraction(1.0), 0.16);
  EXPECT_DOUBLE_EQ(m.load_fraction(0.5, 500'000.0), 0.64);
  EXPECT_EQ(m.load_fraction(0.0), 0.0);
  m.reset();
  EXPECT_EQ(m.bits(), 0u);
}

}  // namespace
}  // namespace hil::can
