// The two CRCs of UAVCAN v0.
//
// Transfer CRC (v0 spec, "CAN bus transport layer"): CRC-16-CCITT-FALSE, init 0xFFFF,
// poly 0x1021, not reflected, no final xor (check value over "123456789" = 0x29B1). Computed
// over the data type signature (8 bytes, least significant byte first) followed by the payload;
// sent low byte first at the start of the first frame of a multi-frame transfer.
//
// Data type signature (v0 spec, "Data structure description language"): CRC-64-WE, init and
// final xor 0xFFFF'FFFF'FFFF'FFFF, poly 0x42F0E1EBA9EA3693, not reflected (check value
// 0x62EC59E3F1A4F00A). The DSDL signature is that CRC over the normalized definition (full
// name, then one line per field "<cast mode> <type> <name>", constants and comments dropped,
// "---" between request and response). The data type signature then extends it, for every field
// of compound type in order, with that type's data type signature and with the running value
// (both 8 bytes little endian), as pydronecan's CompoundType.get_data_type_signature() does.
// Tests recompute every signature used here from the DSDL files this way
// (tests/test_crc_signature.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace hil::can {

inline constexpr std::uint16_t kCrc16Initial = 0xFFFFu;

constexpr std::uint16_t crc16_add_byte(std::uint16_t crc, std::uint8_t byte) {
  crc = static_cast<std::uint16_t>(crc ^ static_cast<std::uint16_t>(byte << 8));
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 0x8000u) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u) : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

constexpr std::uint16_t crc16_add(std::uint16_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t b : bytes) crc = crc16_add_byte(crc, b);
  return crc;
}

// Signature bytes least significant first (libcanard crcAddSignature).
constexpr std::uint16_t crc16_add_signature(std::uint16_t crc, std::uint64_t data_type_signature) {
  for (int shift = 0; shift < 64; shift += 8) {
    crc = crc16_add_byte(crc, static_cast<std::uint8_t>(data_type_signature >> shift));
  }
  return crc;
}

// CRC of a multi-frame transfer with this signature and payload.
constexpr std::uint16_t transfer_crc(std::uint64_t data_type_signature, std::span<const std::uint8_t> payload) {
  return crc16_add(crc16_add_signature(kCrc16Initial, data_type_signature), payload);
}

// CRC-64-WE as a running state (pydronecan dsdl.signature.Signature).
class Crc64We {
 public:
  static constexpr std::uint64_t kPoly = 0x42F0E1EBA9EA3693ull;
  static constexpr std::uint64_t kMask = ~0ull;

  constexpr Crc64We() = default;
  // Continue from a finished value (Signature(extend_from=...)).
  static constexpr Crc64We extend_from(std::uint64_t value) {
    Crc64We c;
    c.state_ = value ^ kMask;
    return c;
  }
  constexpr void add(std::uint8_t byte) {
    state_ ^= std::uint64_t{byte} << 56;
    for (int bit = 0; bit < 8; ++bit) {
      state_ = (state_ & (1ull << 63)) != 0 ? (state_ << 1) ^ kPoly : state_ << 1;
    }
  }
  constexpr void add(std::string_view text) {
    for (const char ch : text) add(static_cast<std::uint8_t>(ch));
  }
  constexpr void add_u64_le(std::uint64_t v) {
    for (int shift = 0; shift < 64; shift += 8) add(static_cast<std::uint8_t>(v >> shift));
  }
  constexpr std::uint64_t value() const { return state_ ^ kMask; }

 private:
  std::uint64_t state_ = kMask;
};

// DSDL signature of a normalized definition (see the header comment for its form).
constexpr std::uint64_t dsdl_signature(std::string_view normalized_definition) {
  Crc64We c;
  c.add(normalized_definition);
  return c.value();
}

// Data type signature: the DSDL signature extended with the data type signatures of the nested
// compound fields, in field order.
constexpr std::uint64_t data_type_signature(std::string_view normalized_definition,
                                            std::span<const std::uint64_t> nested_type_signatures = {}) {
  Crc64We c = Crc64We::extend_from(dsdl_signature(normalized_definition));
  for (const std::uint64_t nested : nested_type_signatures) {
    const std::uint64_t running = c.value();
    c.add_u64_le(nested);
    c.add_u64_le(running);
  }
  return c.value();
}

}  // namespace hil::can
