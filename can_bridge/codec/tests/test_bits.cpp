// Bit packing (UAVCAN v0 "Data serialization", libcanard canardEncodeScalar layout), saturation
// and float16.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "hil/can/bits.hpp"

namespace hil::can {
namespace {

std::vector<std::uint8_t> pack(auto&& body, std::size_t capacity = 16) {
  std::vector<std::uint8_t> buf(capacity, 0xEE);  // garbage: the writer must clear what it uses
  BitWriter w(buf);
  body(w);
  EXPECT_TRUE(w.ok());
  buf.resize(w.byte_size());
  return buf;
}

TEST(BitWriter, MsbFirstAcrossBytes) {
  // 3 bits 101, then 0xAB: 101 10101 | 011 (rest zero).
  const auto b = pack([](BitWriter& w) {
    w.write_unsigned(0b101, 3);
    w.write_unsigned(0xAB, 8);
  });
  EXPECT_EQ(b, (std::vector<std::uint8_t>{0xB5, 0x60}));
}

TEST(BitWriter, LittleEndianWithLeftAlignedTopByte) {
  // 12-bit 0xABC: low byte BC, then the top 4 bits (0xA) left aligned.
  EXPECT_EQ(pack([](BitWriter& w) { w.write_unsigned(0xABC, 12); }), (std::vector<std::uint8_t>{0xBC, 0xA0}));
  // int14 -1 = 0x3FFF: FF, then 6 ones.
  EXPECT_EQ(pack([](BitWriter& w) { w.write_signed(-1, 14); }), (std::vector<std::uint8_t>{0xFF, 0xFC}));
  // int14 1000 = 0x03E8: E8, then 000011 -- the first bits of the docs/dronecan.md RawCommand vector.
  EXPECT_EQ(pack([](BitWriter& w) { w.write_signed(1000, 14); }), (std::vector<std::uint8_t>{0xE8, 0x0C}));
  // uint32 is plain little endian.
  EXPECT_EQ(pack([](BitWriter& w) { w.write_unsigned(0x12345678, 32); }), (std::vector<std::uint8_t>{0x78, 0x56, 0x34, 0x12}));
  // float16 1.0 = 0x3C00.
  EXPECT_EQ(pack([](BitWriter& w) { w.write_float16_bits(float16_from_float(1.0f)); }), (std::vector<std::uint8_t>{0x00, 0x3C}));
}

TEST(BitWriter, OverflowIsRefused) {
  std::vector<std::uint8_t> buf(2);
  BitWriter w(buf);
  w.write_unsigned(1, 10);
  EXPECT_TRUE(w.ok());
  w.write_unsigned(0x7F, 7);  // 17 bits > 16
  EXPECT_FALSE(w.ok());
  EXPECT_EQ(w.bit_offset(), 10u);
  BitWriter z(buf);
  z.write_unsigned(1, 0);
  EXPECT_FALSE(z.ok());
}

TEST(BitReader, OverrunReturnsZeroAndFails) {
  const std::vector<std::uint8_t> buf{0xFF};
  BitReader r(buf);
  EXPECT_EQ(r.read_unsigned(5), 0x1Fu);
  EXPECT_EQ(r.read_unsigned(4), 0u);
  EXPECT_FALSE(r.ok());
}

TEST(BitCodec, RandomScalarsRoundTrip) {
  std::mt19937_64 rng(1234);
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<std::uint8_t> buf(64);
    std::vector<std::pair<unsigned, std::uint64_t>> fields;
    BitWriter w(buf);
    while (true) {
      const unsigned bits = 1 + static_cast<unsigned>(rng() % 64);
      if (w.bit_offset() + bits > buf.size() * 8) break;
      const std::uint64_t v = rng() & unsigned_max(bits);
      w.write_unsigned(v, bits);
      fields.emplace_back(bits, v);
    }
    ASSERT_TRUE(w.ok());
    BitReader r(buf);
    for (const auto& [bits, v] : fields) {
      ASSERT_EQ(r.read_unsigned(bits), v) << bits;
    }
    ASSERT_TRUE(r.ok());
  }
}

TEST(BitCodec, SignedSignExtension) {
  for (unsigned bits = 2; bits <= 64; ++bits) {
    for (const std::int64_t v : {signed_min(bits), std::int64_t{-1}, std::int64_t{0}, std::int64_t{1}, signed_max(bits)}) {
      std::vector<std::uint8_t> buf(9);
      BitWriter w(buf);
      w.write_unsigned(1, 1);  // misalign
      w.write_signed(v, bits);
      BitReader r(buf);
      r.read_unsigned(1);
      EXPECT_EQ(r.read_signed(bits), v) << bits;
    }
  }
}

TEST(Saturation, Integers) {
  EXPECT_EQ(saturate_signed(-9000, 14), -8192);
  EXPECT_EQ(saturate_signed(9000, 14), 8191);
  EXPECT_EQ(saturate_signed(-5, 14), -5);
  EXPECT_EQ(saturate_signed(200000, 18), 131071);
  EXPECT_EQ(saturate_signed(INT64_MIN, 64), INT64_MIN);
  EXPECT_EQ(saturate_unsigned(200, 7), 127u);
  EXPECT_EQ(saturate_unsigned(31, 5), 31u);
  EXPECT_EQ(saturate_unsigned(UINT64_MAX, 64), UINT64_MAX);
  EXPECT_EQ(array_length_prefix_bits(255), 8u);
  EXPECT_EQ(array_length_prefix_bits(20), 5u);
  EXPECT_EQ(array_length_prefix_bits(16), 5u);
  EXPECT_EQ(array_length_prefix_bits(15), 4u);
}

float f(std::uint16_t h) { return float_from_float16(h); }

TEST(Float16, EdgeCases) {
  EXPECT_EQ(float16_from_float(0.0f), 0x0000);
  EXPECT_EQ(float16_from_float(-0.0f), 0x8000);
  EXPECT_EQ(float16_from_float(1.0f), 0x3C00);
  EXPECT_EQ(float16_from_float(-2.0f), 0xC000);
  EXPECT_EQ(float16_from_float(0.1f), 0x2E66);
  EXPECT_EQ(float16_from_float(1.0f / 3.0f), 0x3555);
  EXPECT_EQ(float16_from_float(65504.0f), 0x7BFF);
  EXPECT_EQ(float16_from_float(65519.99f), 0x7BFF);
  EXPECT_EQ(float16_from_float(65520.0f), 0x7C00);  // overflow (truncated cast) -> inf
  EXPECT_EQ(float16_from_float(-1e9f), 0xFC00);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::infinity()), 0x7C00);
  EXPECT_EQ(float16_from_float(-std::numeric_limits<float>::infinity()), 0xFC00);
  const std::uint16_t nan = float16_from_float(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(nan & 0x7C00, 0x7C00);
  EXPECT_NE(nan & 0x03FF, 0);
  EXPECT_TRUE(std::isnan(f(nan)));
  EXPECT_TRUE(std::isnan(f(0x7C01)));                                                 // signalling half NaN stays NaN
  EXPECT_TRUE(std::isnan(f(float16_from_float(std::bit_cast<float>(0x7F800001u)))));  // float sNaN
  EXPECT_EQ(f(0x7C00), std::numeric_limits<float>::infinity());
  EXPECT_EQ(f(0xFC00), -std::numeric_limits<float>::infinity());
  // Subnormals: 2^-24 is the smallest, 2^-14 the smallest normal.
  EXPECT_EQ(float16_from_float(std::ldexp(1.0f, -14)), 0x0400);
  EXPECT_EQ(float16_from_float(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(float16_from_float(std::ldexp(1.0f, -25)), 0x0000);     // tie -> even 0
  EXPECT_EQ(float16_from_float(std::ldexp(1.0001f, -25)), 0x0001);  // above the tie
  EXPECT_EQ(float16_from_float(std::ldexp(3.0f, -25)), 0x0002);     // 1.5 ulp: tie -> even 2
  EXPECT_EQ(float16_from_float(-std::ldexp(1.0f, -26)), 0x8000);    // -> -0
  EXPECT_EQ(float16_from_float(std::ldexp(1023.5f, -24)), 0x0400);  // tie -> carries to normal
  EXPECT_EQ(float16_from_float(std::ldexp(1.0f, -130)), 0x0000);    // float subnormal
  EXPECT_EQ(f(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(f(0x03FF), std::ldexp(1023.0f, -24));
  // Ties to even in the normal range.
  EXPECT_EQ(float16_from_float(1.0f + std::ldexp(1.0f, -11)), 0x3C00);
  EXPECT_EQ(float16_from_float(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3C02);
  EXPECT_EQ(float16_from_float(1.0f + std::ldexp(1.0f, -11) + std::ldexp(1.0f, -20)), 0x3C01);
  EXPECT_EQ(float16_from_float(2047.0f / 1024.0f + std::ldexp(1.0f, -11)), 0x4000);  // mantissa carry
}

TEST(Float16, SaturatedCast) {
  EXPECT_EQ(saturate_float16(1e6f), 65504.0f);
  EXPECT_EQ(saturate_float16(-65536.0f), -65504.0f);
  EXPECT_EQ(saturate_float16(12.5f), 12.5f);
  EXPECT_EQ(saturate_float16(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(saturate_float16(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(float16_from_float(saturate_float16(70000.0f)), 0x7BFF);
}

TEST(Float16, EveryHalfRoundTrips) {
  for (std::uint32_t h = 0; h <= 0xFFFF; ++h) {
    const auto half = static_cast<std::uint16_t>(h);
    const float x = float_from_float16(half);
    if ((half & 0x7C00) == 0x7C00 && (half & 0x03FF) != 0) {
      ASSERT_TRUE(std::isnan(x)) << h;
      const std::uint16_t back = float16_from_float(x);
      ASSERT_TRUE((back & 0x7C00) == 0x7C00 && (back & 0x03FF) != 0) << h;
      ASSERT_EQ(back & 0x8000, half & 0x8000) << h;
    } else {
      ASSERT_EQ(float16_from_float(x), half) << h;
    }
  }
}

// Against a double-precision reference: the result is the nearest half, ties to even.
TEST(Float16, RandomFloatsRoundToNearestEven) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> log_mag(-27.0f, 16.5f);
  for (int i = 0; i < 200000; ++i) {
    const float x = std::exp2(log_mag(rng)) * ((rng() & 1) != 0 ? -1.0f : 1.0f);
    const std::uint16_t h = float16_from_float(x);
    const double fx = f(h);
    if (std::isinf(fx)) {
      ASSERT_GE(std::fabs(x), 65520.0f) << x;
      continue;
    }
    const double err = std::fabs(static_cast<double>(x) - fx);
    // Neighbours of h in the same sign: h-1 and h+1 on the magnitude.
    const std::uint16_t mag = h & 0x7FFF;
    for (const int d : {-1, 1}) {
      const int m = static_cast<int>(mag) + d;
      if (m < 0 || m > 0x7BFF) continue;
      const double fn = f(static_cast<std::uint16_t>((h & 0x8000) | m));
      const double err_n = std::fabs(static_cast<double>(x) - fn);
      ASSERT_LE(err, err_n) << x;
      if (err == err_n) {
        ASSERT_EQ(h & 1, 0) << x;  // tie: even mantissa
      }
    }
  }
}

}  // namespace
}  // namespace hil::can
