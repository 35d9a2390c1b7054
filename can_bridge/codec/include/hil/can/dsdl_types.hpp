// The DroneCAN data types the bridge and the virtual ESCs speak, as plain structs with
// encode/decode. Layouts from can_bridge/codec/dsdl/uavcan/ (cited per type); every field is in
// the DSDL default cast mode "saturated" except GlobalTimeSync's "truncated uint56".
//
// encode() clamps each field to its DSDL range (and array counts to their maximum), then packs;
// it cannot fail. decode() returns false when the payload does not have exactly the size the
// layout implies (a fixed-size type of another length, a tail array with leftover bytes or more
// than its maximum elements, a truncated field); `out` is then unspecified.
//
// Tail array optimisation (v0 spec, "Data serialization"): the last field of a type, when it is a
// dynamic array of elements of at least 8 bits, has no length prefix; its length is what is left
// of the payload. Other dynamic arrays have a prefix of array_length_prefix_bits(max) bits.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hil/can/frame.hpp"

namespace hil::can {

// A serialized payload in a fixed buffer (no allocation).
template <std::size_t Capacity>
struct Payload {
  std::array<std::uint8_t, Capacity> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> view() const { return {bytes.data(), size}; }
};

// uavcan.equipment.esc.RawCommand (1030): int14[<=20] cmd, tail array.
struct RawCommand {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1030;
  static constexpr std::uint64_t kSignature = 0x217F5C87D7EC951Dull;
  static constexpr std::size_t kMaxCommands = 20;
  static constexpr unsigned kCommandBits = 14;
  static constexpr std::size_t kMaxPayloadBytes = (kMaxCommands * kCommandBits + 7) / 8;  // 35
  static constexpr std::int16_t kCommandMin = -8192;
  static constexpr std::int16_t kCommandMax = 8191;

  std::array<std::int16_t, kMaxCommands> cmd{};
  std::uint8_t count = 0;  // > 20 is sent as 20
};

// uavcan.equipment.esc.RPMCommand (1031): int18[<=20] rpm, tail array.
struct RPMCommand {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1031;
  static constexpr std::uint64_t kSignature = 0xCE0F9F621CF7E70Bull;
  static constexpr std::size_t kMaxCommands = 20;
  static constexpr unsigned kRpmBits = 18;
  static constexpr std::size_t kMaxPayloadBytes = (kMaxCommands * kRpmBits + 7) / 8;  // 45
  static constexpr std::int32_t kRpmMin = -131072;
  static constexpr std::int32_t kRpmMax = 131071;

  std::array<std::int32_t, kMaxCommands> rpm{};
  std::uint8_t count = 0;
};

// uavcan.equipment.esc.Status (1034): uint32 error_count, float16 voltage, float16 current,
// float16 temperature, int18 rpm, uint7 power_rating_pct, uint5 esc_index = 110 bits.
// Unknown values should be NaN (DSDL comment).
struct EscStatus {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1034;
  static constexpr std::uint64_t kSignature = 0xA9AF28AEA2FBB254ull;
  static constexpr std::size_t kMaxPayloadBytes = 14;

  std::uint32_t error_count = 0;
  float voltage_v = 0.0f;
  float current_a = 0.0f;
  float temperature_k = 0.0f;
  std::int32_t rpm = 0;               // int18
  std::uint8_t power_rating_pct = 0;  // uint7, 0..127
  std::uint8_t esc_index = 0;         // uint5, 0..31
};

// uavcan.equipment.esc.StatusExtended (1036), the current layout (its signature
// 0x02DC203C50960EDC is recomputed from this field list in the tests): uint7 input_pct,
// uint7 output_pct, int9 motor_temperature_degC, uint9 motor_angle, uint19 status_flags,
// uint5 esc_index = 56 bits.
struct EscStatusExtended {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 1036;
  static constexpr std::uint64_t kSignature = 0x02DC203C50960EDCull;
  static constexpr std::size_t kMaxPayloadBytes = 7;

  std::uint8_t input_pct = 0;               // uint7
  std::uint8_t output_pct = 0;              // uint7
  std::int16_t motor_temperature_degc = 0;  // int9, -256..255
  std::uint16_t motor_angle_deg = 0;        // uint9, 0..511 (0..360 used)
  std::uint32_t status_flags = 0;           // uint19, product-defined failure flags
  std::uint8_t esc_index = 0;               // uint5
};

// uavcan.protocol.NodeStatus (341): uint32 uptime_sec, uint2 health, uint3 mode, uint3 sub_mode,
// uint16 vendor_specific_status_code = 56 bits.
struct NodeStatus {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 341;
  static constexpr std::uint64_t kSignature = 0x0F0868D0C1A7C6F1ull;
  static constexpr std::size_t kMaxPayloadBytes = 7;
  static constexpr std::uint16_t kMaxBroadcastingPeriodMs = 1000;
  static constexpr std::uint16_t kMinBroadcastingPeriodMs = 2;
  static constexpr std::uint16_t kOfflineTimeoutMs = 3000;

  static constexpr std::uint8_t kHealthOk = 0;
  static constexpr std::uint8_t kHealthWarning = 1;
  static constexpr std::uint8_t kHealthError = 2;
  static constexpr std::uint8_t kHealthCritical = 3;
  static constexpr std::uint8_t kModeOperational = 0;
  static constexpr std::uint8_t kModeInitialization = 1;
  static constexpr std::uint8_t kModeMaintenance = 2;
  static constexpr std::uint8_t kModeSoftwareUpdate = 3;
  static constexpr std::uint8_t kModeOffline = 7;

  std::uint32_t uptime_sec = 0;
  std::uint8_t health = kHealthOk;       // uint2
  std::uint8_t mode = kModeOperational;  // uint3
  std::uint8_t sub_mode = 0;             // uint3
  std::uint16_t vendor_specific_status_code = 0;
};

// uavcan.protocol.GlobalTimeSync (4): truncated uint56 previous_transmission_timestamp_usec.
// Signature 0x20271116A793C2DB, recomputed from the DSDL in the tests. "truncated": values of
// 2^56 and above keep their low 56 bits (not clamped).
struct GlobalTimeSync {
  static constexpr TransferKind kKind = TransferKind::kMessage;
  static constexpr std::uint16_t kDataTypeId = 4;
  static constexpr std::uint64_t kSignature = 0x20271116A793C2DBull;
  static constexpr std::size_t kMaxPayloadBytes = 7;
  static constexpr std::uint16_t kMaxBroadcastingPeriodMs = 1100;
  static constexpr std::uint16_t kMinBroadcastingPeriodMs = 40;

  std::uint64_t previous_transmission_timestamp_usec = 0;  // 0 in the first message
};

// uavcan.protocol.SoftwareVersion (nested): uint8 major, uint8 minor, uint8 optional_field_flags,
// uint32 vcs_commit, uint64 image_crc = 15 bytes.
struct SoftwareVersion {
  static constexpr std::uint8_t kOptionalFieldFlagVcsCommit = 1;
  static constexpr std::uint8_t kOptionalFieldFlagImageCrc = 2;

  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t optional_field_flags = 0;
  std::uint32_t vcs_commit = 0;
  std::uint64_t image_crc = 0;
};

// uavcan.protocol.HardwareVersion (nested): uint8 major, uint8 minor, uint8[16] unique_id,
// uint8[<=255] certificate_of_authenticity. Inside GetNodeInfo.Response it is not the last field,
// so the certificate has an 8-bit length prefix.
struct HardwareVersion {
  static constexpr std::size_t kMaxCertificateBytes = 255;

  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::array<std::uint8_t, 16> unique_id{};
  std::array<std::uint8_t, kMaxCertificateBytes> certificate_of_authenticity{};
  std::uint8_t certificate_of_authenticity_length = 0;
};

// A unique_id for a node this product emulates: FNV-1a 64 of `key` (what names the node in its
// run, e.g. "org.hil.virtual_esc/<airframe>/rotor2/node22"), twice with two offsets; the same
// key gives the same id, and it is never all zero ("All zeros is not a valid UID").
inline std::array<std::uint8_t, 16> unique_id_of(std::string_view key) {
  std::array<std::uint8_t, 16> id{};
  for (std::size_t half = 0; half < 2; ++half) {
    std::uint64_t h = 0xcbf29ce484222325ull ^ half;
    for (const char c : key) h = (h ^ static_cast<std::uint8_t>(c)) * 0x100000001b3ull;
    for (std::size_t b = 0; b < 8; ++b) id[8 * half + b] = static_cast<std::uint8_t>(h >> (8 * b));
  }
  if (std::all_of(id.begin(), id.end(), [](std::uint8_t b) { return b == 0; })) id[0] = 1;
  return id;
}

// uavcan.protocol.GetNodeInfo (service 1), request: empty.
struct GetNodeInfoRequest {
  static constexpr TransferKind kKind = TransferKind::kRequest;
  static constexpr std::uint16_t kDataTypeId = 1;
  static constexpr std::uint64_t kSignature = 0xEE468A8121C46A9Eull;
  static constexpr std::size_t kMaxPayloadBytes = 0;
};

// uavcan.protocol.GetNodeInfo (service 1), response: NodeStatus status, SoftwareVersion
// software_version, HardwareVersion hardware_version, uint8[<=80] name (tail array).
// 7 + 15 + (2 + 16 + 1 + 255) + 80 = 376 bytes at most: the largest payload of this codec.
struct GetNodeInfoResponse {
  static constexpr TransferKind kKind = TransferKind::kResponse;
  static constexpr std::uint16_t kDataTypeId = 1;
  static constexpr std::uint64_t kSignature = 0xEE468A8121C46A9Eull;
  static constexpr std::size_t kMaxNameLength = 80;
  static constexpr std::size_t kMaxPayloadBytes =
      7 + 15 + (2 + 16 + 1 + HardwareVersion::kMaxCertificateBytes) + kMaxNameLength;  // 376

  NodeStatus status;
  SoftwareVersion software_version;
  HardwareVersion hardware_version;
  std::array<char, kMaxNameLength> name{};  // ASCII, not NUL terminated
  std::uint8_t name_length = 0;

  // Sets `name` (longer names are cut at 80 characters).
  void set_name(std::string_view text) {
    name_length = static_cast<std::uint8_t>(std::min(text.size(), kMaxNameLength));
    std::copy_n(text.data(), name_length, name.begin());
  }
  std::string_view name_view() const { return {name.data(), std::min<std::size_t>(name_length, kMaxNameLength)}; }
};

// uavcan.protocol.param.Value (union, 3-bit tag): empty, int64 integer_value, float32
// real_value, uint8 boolean_value, uint8[<=128] string_value (never the last field of a type
// here, so the string has an 8-bit length prefix). Layouts: dsdl/uavcan/protocol/param/.
struct ParamValue {
  enum class Tag : std::uint8_t { kEmpty = 0, kInteger = 1, kReal = 2, kBoolean = 3, kString = 4 };
  static constexpr std::size_t kMaxStringLength = 128;
  static constexpr std::size_t kMaxBits = 3 + 8 + 8 * kMaxStringLength;  // the string: the largest member

  Tag tag = Tag::kEmpty;
  std::int64_t integer_value = 0;
  float real_value = 0.0f;
  std::uint8_t boolean_value = 0;
  std::array<char, kMaxStringLength> string_value{};
  std::uint8_t string_length = 0;

  static ParamValue integer(std::int64_t v) { return {.tag = Tag::kInteger, .integer_value = v}; }
  static ParamValue real(float v) { return {.tag = Tag::kReal, .real_value = v}; }
};

// uavcan.protocol.param.NumericValue (union, 2-bit tag): empty, int64, float32.
struct ParamNumericValue {
  enum class Tag : std::uint8_t { kEmpty = 0, kInteger = 1, kReal = 2 };
  static constexpr std::size_t kMaxBits = 2 + 64;

  Tag tag = Tag::kEmpty;
  std::int64_t integer_value = 0;
  float real_value = 0.0f;

  static ParamNumericValue integer(std::int64_t v) { return {.tag = Tag::kInteger, .integer_value = v}; }
  static ParamNumericValue real(float v) { return {.tag = Tag::kReal, .real_value = v}; }
};

// A parameter name (uint8[<=92], the tail array of both GetSet sides).
struct ParamName {
  static constexpr std::size_t kMaxLength = 92;
  std::array<char, kMaxLength> text{};
  std::uint8_t length = 0;
  void set(std::string_view s) {
    length = static_cast<std::uint8_t>(std::min(s.size(), kMaxLength));
    std::copy_n(s.data(), length, text.begin());
  }
  std::string_view view() const { return {text.data(), std::min<std::size_t>(length, kMaxLength)}; }
};

// uavcan.protocol.param.GetSet (service 11), request: uint13 index, Value value, uint8[<=92]
// name. A non-empty name selects by name, else the index; a non-empty value sets.
struct ParamGetSetRequest {
  static constexpr TransferKind kKind = TransferKind::kRequest;
  static constexpr std::uint16_t kDataTypeId = 11;
  static constexpr std::uint64_t kSignature = 0xA7B622F939D1A4D5ull;
  static constexpr std::size_t kMaxPayloadBytes = (13 + ParamValue::kMaxBits + 7) / 8 + ParamName::kMaxLength;  // 223

  std::uint16_t index = 0;  // uint13
  ParamValue value;
  ParamName name;
};

// Response: void5, Value value, void5, Value default_value, void6, NumericValue max_value,
// void6, NumericValue min_value, uint8[<=92] name. An empty name: no such parameter.
struct ParamGetSetResponse {
  static constexpr TransferKind kKind = TransferKind::kResponse;
  static constexpr std::uint16_t kDataTypeId = 11;
  static constexpr std::uint64_t kSignature = ParamGetSetRequest::kSignature;
  static constexpr std::size_t kMaxPayloadBytes =
      (2 * (5 + ParamValue::kMaxBits) + 2 * (6 + ParamNumericValue::kMaxBits) + 7) / 8 + ParamName::kMaxLength;  // 370

  ParamValue value, default_value;
  ParamNumericValue max_value, min_value;
  ParamName name;
};

// uavcan.protocol.param.ExecuteOpcode (service 10): uint8 opcode, int48 argument ->
// int48 argument, bool ok.
struct ParamExecuteOpcodeRequest {
  static constexpr TransferKind kKind = TransferKind::kRequest;
  static constexpr std::uint16_t kDataTypeId = 10;
  static constexpr std::uint64_t kSignature = 0x3B131AC5EB69D2CDull;
  static constexpr std::size_t kMaxPayloadBytes = 7;
  static constexpr std::uint8_t kOpcodeSave = 0;
  static constexpr std::uint8_t kOpcodeErase = 1;

  std::uint8_t opcode = kOpcodeSave;
  std::int64_t argument = 0;  // int48
};
struct ParamExecuteOpcodeResponse {
  static constexpr TransferKind kKind = TransferKind::kResponse;
  static constexpr std::uint16_t kDataTypeId = 10;
  static constexpr std::uint64_t kSignature = ParamExecuteOpcodeRequest::kSignature;
  static constexpr std::size_t kMaxPayloadBytes = 7;  // 49 bits

  std::int64_t argument = 0;  // int48
  bool ok = false;
};

// uavcan.protocol.RestartNode (service 5): uint40 magic_number -> bool ok.
struct RestartNodeRequest {
  static constexpr TransferKind kKind = TransferKind::kRequest;
  static constexpr std::uint16_t kDataTypeId = 5;
  static constexpr std::uint64_t kSignature = 0x569E05394A3017F0ull;
  static constexpr std::size_t kMaxPayloadBytes = 5;
  static constexpr std::uint64_t kMagicNumber = 0xACCE551B1Eull;

  std::uint64_t magic_number = 0;  // uint40
};
struct RestartNodeResponse {
  static constexpr TransferKind kKind = TransferKind::kResponse;
  static constexpr std::uint16_t kDataTypeId = 5;
  static constexpr std::uint64_t kSignature = RestartNodeRequest::kSignature;
  static constexpr std::size_t kMaxPayloadBytes = 1;

  bool ok = false;
};

// Largest payload of any type above: the receiver's and the transmitter's buffer size.
inline constexpr std::size_t kMaxPayloadBytes = GetNodeInfoResponse::kMaxPayloadBytes;
static_assert(ParamGetSetResponse::kMaxPayloadBytes <= kMaxPayloadBytes && ParamGetSetRequest::kMaxPayloadBytes <= kMaxPayloadBytes);

Payload<RawCommand::kMaxPayloadBytes> encode(const RawCommand& msg);
Payload<RPMCommand::kMaxPayloadBytes> encode(const RPMCommand& msg);
Payload<EscStatus::kMaxPayloadBytes> encode(const EscStatus& msg);
Payload<EscStatusExtended::kMaxPayloadBytes> encode(const EscStatusExtended& msg);
Payload<NodeStatus::kMaxPayloadBytes> encode(const NodeStatus& msg);
Payload<GlobalTimeSync::kMaxPayloadBytes> encode(const GlobalTimeSync& msg);
Payload<1> encode(const GetNodeInfoRequest& msg);  // size 0
Payload<GetNodeInfoResponse::kMaxPayloadBytes> encode(const GetNodeInfoResponse& msg);
Payload<ParamGetSetRequest::kMaxPayloadBytes> encode(const ParamGetSetRequest& msg);
Payload<ParamGetSetResponse::kMaxPayloadBytes> encode(const ParamGetSetResponse& msg);
Payload<ParamExecuteOpcodeRequest::kMaxPayloadBytes> encode(const ParamExecuteOpcodeRequest& msg);
Payload<ParamExecuteOpcodeResponse::kMaxPayloadBytes> encode(const ParamExecuteOpcodeResponse& msg);
Payload<RestartNodeRequest::kMaxPayloadBytes> encode(const RestartNodeRequest& msg);
Payload<RestartNodeResponse::kMaxPayloadBytes> encode(const RestartNodeResponse& msg);

bool decode(std::span<const std::uint8_t> payload, RawCommand& out);
bool decode(std::span<const std::uint8_t> payload, RPMCommand& out);
bool decode(std::span<const std::uint8_t> payload, EscStatus& out);
bool decode(std::span<const std::uint8_t> payload, EscStatusExtended& out);
bool decode(std::span<const std::uint8_t> payload, NodeStatus& out);
bool decode(std::span<const std::uint8_t> payload, GlobalTimeSync& out);
bool decode(std::span<const std::uint8_t> payload, GetNodeInfoRequest& out);
bool decode(std::span<const std::uint8_t> payload, GetNodeInfoResponse& out);
bool decode(std::span<const std::uint8_t> payload, ParamGetSetRequest& out);
bool decode(std::span<const std::uint8_t> payload, ParamGetSetResponse& out);
bool decode(std::span<const std::uint8_t> payload, ParamExecuteOpcodeRequest& out);
bool decode(std::span<const std::uint8_t> payload, ParamExecuteOpcodeResponse& out);
bool decode(std::span<const std::uint8_t> payload, RestartNodeRequest& out);
bool decode(std::span<const std::uint8_t> payload, RestartNodeResponse& out);

}  // namespace hil::can
