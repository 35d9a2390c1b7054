// UAVCAN v0 bit-level serialization (v0 spec, "Data structure description language",
// "Data serialization"), as libcanard v0 canardEncodeScalar / canardDecodeScalar do it:
//  - fields follow each other with no padding, bits filled into bytes MSB first;
//  - a scalar of N bits is laid out little endian: its low byte first, 8 bits per byte; when N is
//    not a multiple of 8 the last (partial) byte holds the value's top N % 8 bits, left aligned,
//    i.e. written MSB first like every other chunk;
//  - signed integers are two's complement in N bits; float16 is IEEE 754 binary16.
// Saturated cast mode (the DSDL default): values are clamped to the field's range before they are
// written; the writer itself truncates (keeps the low N bits), like libcanard.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace hil::can {

// --- Saturation (cast mode "saturated") ---------------------------------------------------

constexpr std::int64_t signed_min(unsigned bit_length) {
  return bit_length >= 64 ? INT64_MIN : -(std::int64_t{1} << (bit_length - 1));
}
constexpr std::int64_t signed_max(unsigned bit_length) {
  return bit_length >= 64 ? INT64_MAX : (std::int64_t{1} << (bit_length - 1)) - 1;
}
constexpr std::uint64_t unsigned_max(unsigned bit_length) {
  return bit_length >= 64 ? UINT64_MAX : (std::uint64_t{1} << bit_length) - 1;
}
constexpr std::int64_t saturate_signed(std::int64_t value, unsigned bit_length) {
  return value < signed_min(bit_length)   ? signed_min(bit_length)
         : value > signed_max(bit_length) ? signed_max(bit_length)
                                          : value;
}
constexpr std::uint64_t saturate_unsigned(std::uint64_t value, unsigned bit_length) {
  return value > unsigned_max(bit_length) ? unsigned_max(bit_length) : value;
}

// --- float16 (IEEE 754 binary16) ----------------------------------------------------------

inline constexpr float kFloat16Max = 65504.0f;

// float -> binary16 bits, round to nearest, ties to even; overflow gives +-inf (truncated cast);
// NaN stays NaN (quiet, sign and top payload bits kept); subnormals are produced exactly.
std::uint16_t float16_from_float(float value);
// binary16 bits -> float (exact: every half is a float).
float float_from_float16(std::uint16_t half);
// Saturated cast (DSDL cast mode spec): finite values clamp to +-65504, inf and NaN preserved.
float saturate_float16(float value);

// --- Bit stream ----------------------------------------------------------------------------

// Writes fields MSB first into a caller's buffer. A write past the end is dropped and clears ok().
class BitWriter {
 public:
  explicit BitWriter(std::span<std::uint8_t> buffer) : buffer_(buffer) {}

  // Low `bit_length` (1..64) bits of `value` (truncating; saturate first).
  void write_unsigned(std::uint64_t value, unsigned bit_length);
  void write_signed(std::int64_t value, unsigned bit_length) { write_unsigned(static_cast<std::uint64_t>(value), bit_length); }
  void write_float16_bits(std::uint16_t half) { write_unsigned(half, 16); }

  bool ok() const { return ok_; }
  std::size_t bit_offset() const { return bit_offset_; }
  std::size_t byte_size() const { return (bit_offset_ + 7) / 8; }

 private:
  void write_chunk(std::uint8_t chunk, unsigned width);  // low `width` bits of chunk, MSB first

  std::span<std::uint8_t> buffer_;
  std::size_t bit_offset_ = 0;
  bool ok_ = true;
};

// Reads fields MSB first. A read past the end returns 0 and clears ok().
class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> buffer) : buffer_(buffer) {}

  std::uint64_t read_unsigned(unsigned bit_length);  // 1..64 bits
  std::int64_t read_signed(unsigned bit_length);     // sign-extended
  std::uint16_t read_float16_bits() { return static_cast<std::uint16_t>(read_unsigned(16)); }

  bool ok() const { return ok_; }
  std::size_t bit_offset() const { return bit_offset_; }
  std::size_t remaining_bits() const { return buffer_.size() * 8 > bit_offset_ ? buffer_.size() * 8 - bit_offset_ : 0; }

 private:
  std::uint8_t read_chunk(unsigned width);

  std::span<const std::uint8_t> buffer_;
  std::size_t bit_offset_ = 0;
  bool ok_ = true;
};

// Length prefix width of a dynamic array with at most `max_size` elements when it is not
// tail-array optimised: the bit length of max_size, i.e. ceil(log2(max_size + 1))
// (pydronecan ArrayType.get_max_bitlen: max_size.bit_length()).
constexpr unsigned array_length_prefix_bits(std::size_t max_size) {
  unsigned bits = 0;
  while (max_size != 0) {
    ++bits;
    max_size >>= 1;
  }
  return bits;
}

}  // namespace hil::can
