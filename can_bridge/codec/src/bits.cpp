#include "hil/can/bits.hpp"

#include <bit>
#include <cmath>

namespace hil::can {

std::uint16_t float16_from_float(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t magnitude = bits & 0x7FFFFFFFu;

  if (magnitude >= 0x7F800000u) {  // inf or NaN
    if (magnitude == 0x7F800000u) return static_cast<std::uint16_t>(sign | 0x7C00u);
    // Quiet NaN; keep the top payload bits.
    return static_cast<std::uint16_t>(sign | 0x7E00u | ((magnitude >> 13) & 0x03FFu));
  }
  // 65520 = 65504 + half an ulp: from there on, round-to-nearest-even gives infinity.
  if (magnitude >= 0x477FF000u) return static_cast<std::uint16_t>(sign | 0x7C00u);

  if (magnitude < 0x38800000u) {  // below 2^-14, the smallest normal half: subnormal or zero
    // Half subnormal = round(|value| / 2^-24). 2^-25 and below round to zero (2^-25 is a tie
    // with even 0); float subnormals are far below that.
    if (magnitude <= 0x33000000u) return sign;
    const std::uint32_t exponent = magnitude >> 23;  // 102..112
    const std::uint32_t mantissa = (magnitude & 0x007FFFFFu) | 0x00800000u;
    const std::uint32_t shift = 126u - exponent;  // 14..24
    std::uint32_t q = mantissa >> shift;
    const std::uint32_t rest = mantissa & ((1u << shift) - 1u);
    const std::uint32_t half_ulp = 1u << (shift - 1u);
    if (rest > half_ulp || (rest == half_ulp && (q & 1u) != 0)) ++q;  // may carry into 0x0400
    return static_cast<std::uint16_t>(sign | q);
  }

  // Normal: rebias the exponent (127 -> 15), keep 10 mantissa bits, round on the 13 dropped.
  std::uint32_t h = ((magnitude >> 23) - 112u) << 10 | ((magnitude >> 13) & 0x03FFu);
  const std::uint32_t rest = magnitude & 0x1FFFu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u) != 0)) ++h;  // a carry bumps the exponent
  return static_cast<std::uint16_t>(sign | h);
}

float float_from_float16(std::uint16_t half) {
  const std::uint32_t sign = std::uint32_t{half & 0x8000u} << 16;
  const std::uint32_t exponent = (half >> 10) & 0x1Fu;
  const std::uint32_t mantissa = half & 0x03FFu;
  if (exponent == 0) {  // zero or subnormal: mantissa * 2^-24, exact in float
    const float magnitude = static_cast<float>(mantissa) * (1.0f / 16777216.0f);
    return sign != 0 ? -magnitude : magnitude;
  }
  if (exponent == 31) {
    return std::bit_cast<float>(sign | 0x7F800000u | (mantissa != 0 ? 0x00400000u | mantissa << 13 : 0u));
  }
  return std::bit_cast<float>(sign | (exponent + 112u) << 23 | mantissa << 13);
}

float saturate_float16(float value) {
  if (std::isnan(value) || std::isinf(value)) return value;
  if (value > kFloat16Max) return kFloat16Max;
  if (value < -kFloat16Max) return -kFloat16Max;
  return value;
}

void BitWriter::write_chunk(std::uint8_t chunk, unsigned width) {
  for (unsigned i = width; i-- > 0;) {
    const std::size_t byte_index = bit_offset_ / 8;
    const unsigned bit_in_byte = static_cast<unsigned>(bit_offset_ % 8);
    if (bit_in_byte == 0) buffer_[byte_index] = 0;  // fresh byte: padding bits end up zero
    if (((chunk >> i) & 1u) != 0) buffer_[byte_index] = static_cast<std::uint8_t>(buffer_[byte_index] | (0x80u >> bit_in_byte));
    ++bit_offset_;
  }
}

void BitWriter::write_unsigned(std::uint64_t value, unsigned bit_length) {
  if (bit_length == 0 || bit_length > 64 || !ok_ || bit_offset_ + bit_length > buffer_.size() * 8) {
    ok_ = false;
    return;
  }
  // Little endian chunks of 8 bits; the last chunk is the remaining top bits.
  for (unsigned done = 0; done < bit_length; done += 8) {
    const unsigned width = bit_length - done < 8 ? bit_length - done : 8;
    write_chunk(static_cast<std::uint8_t>(value >> done), width);
  }
}

std::uint8_t BitReader::read_chunk(unsigned width) {
  std::uint8_t chunk = 0;
  for (unsigned i = 0; i < width; ++i) {
    const std::uint8_t byte = buffer_[bit_offset_ / 8];
    const unsigned bit = (byte >> (7u - bit_offset_ % 8)) & 1u;
    chunk = static_cast<std::uint8_t>(chunk << 1 | bit);
    ++bit_offset_;
  }
  return chunk;
}

std::uint64_t BitReader::read_unsigned(unsigned bit_length) {
  if (bit_length == 0 || bit_length > 64 || !ok_ || bit_length > remaining_bits()) {
    ok_ = false;
    return 0;
  }
  std::uint64_t value = 0;
  for (unsigned done = 0; done < bit_length; done += 8) {
    const unsigned width = bit_length - done < 8 ? bit_length - done : 8;
    value |= std::uint64_t{read_chunk(width)} << done;
  }
  return value;
}

std::int64_t BitReader::read_signed(unsigned bit_length) {
  std::uint64_t value = read_unsigned(bit_length);
  if (bit_length < 64 && bit_length > 0 && ((value >> (bit_length - 1)) & 1u) != 0) {
    value |= ~std::uint64_t{0} << bit_length;  // sign extension
  }
  return static_cast<std::int64_t>(value);
}

}  // namespace hil::can
