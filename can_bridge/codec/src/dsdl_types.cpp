#include "hil/can/dsdl_types.hpp"

#include <bit>

#include "hil/can/bits.hpp"

namespace hil::can {
namespace {

// Saturated signed/unsigned field writes (cast mode "saturated").
void put_signed(BitWriter& w, std::int64_t value, unsigned bits) { w.write_signed(saturate_signed(value, bits), bits); }
void put_unsigned(BitWriter& w, std::uint64_t value, unsigned bits) { w.write_unsigned(saturate_unsigned(value, bits), bits); }
void put_float16(BitWriter& w, float value) { w.write_float16_bits(float16_from_float(saturate_float16(value))); }
float get_float16(BitReader& r) { return float_from_float16(r.read_float16_bits()); }

template <std::size_t N>
Payload<N> finish(const BitWriter& w, Payload<N>& p) {
  p.size = w.ok() ? w.byte_size() : 0;  // !ok cannot happen: buffers are sized for the maximum
  return p;
}

// Exactly `bytes` long and fully read: the check of every fixed-size layout.
bool fixed_size_ok(std::span<const std::uint8_t> payload, std::size_t bytes, const BitReader& r) {
  return payload.size() == bytes && r.ok();
}

// Element count of a tail array of `element_bits`-bit elements in what remains of the payload:
// floor(remaining / element_bits), valid only if the leftover is padding (< 8 bits) and the count
// is within `max_count`.
bool tail_array_count(const BitReader& r, unsigned element_bits, std::size_t max_count, std::size_t& count) {
  const std::size_t remaining = r.remaining_bits();
  count = remaining / element_bits;
  return count <= max_count && remaining - count * element_bits < 8;
}

// --- nested types (uavcan.protocol.*) --------------------------------------------------------

void write_node_status(BitWriter& w, const NodeStatus& s) {
  put_unsigned(w, s.uptime_sec, 32);
  put_unsigned(w, s.health, 2);
  put_unsigned(w, s.mode, 3);
  put_unsigned(w, s.sub_mode, 3);
  put_unsigned(w, s.vendor_specific_status_code, 16);
}
void read_node_status(BitReader& r, NodeStatus& s) {
  s.uptime_sec = static_cast<std::uint32_t>(r.read_unsigned(32));
  s.health = static_cast<std::uint8_t>(r.read_unsigned(2));
  s.mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  s.sub_mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  s.vendor_specific_status_code = static_cast<std::uint16_t>(r.read_unsigned(16));
}

void write_software_version(BitWriter& w, const SoftwareVersion& v) {
  put_unsigned(w, v.major, 8);
  put_unsigned(w, v.minor, 8);
  put_unsigned(w, v.optional_field_flags, 8);
  put_unsigned(w, v.vcs_commit, 32);
  put_unsigned(w, v.image_crc, 64);
}
void read_software_version(BitReader& r, SoftwareVersion& v) {
  v.major = static_cast<std::uint8_t>(r.read_unsigned(8));
  v.minor = static_cast<std::uint8_t>(r.read_unsigned(8));
  v.optional_field_flags = static_cast<std::uint8_t>(r.read_unsigned(8));
  v.vcs_commit = static_cast<std::uint32_t>(r.read_unsigned(32));
  v.image_crc = r.read_unsigned(64);
}

// HardwareVersion as a non-last field: the certificate (uint8[<=255]) has an 8-bit prefix.
void write_hardware_version(BitWriter& w, const HardwareVersion& v) {
  put_unsigned(w, v.major, 8);
  put_unsigned(w, v.minor, 8);
  for (const std::uint8_t b : v.unique_id) put_unsigned(w, b, 8);
  const std::size_t n = v.certificate_of_authenticity_length;  // uint8: never above 255
  put_unsigned(w, n, array_length_prefix_bits(HardwareVersion::kMaxCertificateBytes));
  for (std::size_t i = 0; i < n; ++i) put_unsigned(w, v.certificate_of_authenticity[i], 8);
}
void read_hardware_version(BitReader& r, HardwareVersion& v) {
  v.major = static_cast<std::uint8_t>(r.read_unsigned(8));
  v.minor = static_cast<std::uint8_t>(r.read_unsigned(8));
  for (std::uint8_t& b : v.unique_id) b = static_cast<std::uint8_t>(r.read_unsigned(8));
  const auto n = static_cast<std::uint8_t>(r.read_unsigned(array_length_prefix_bits(HardwareVersion::kMaxCertificateBytes)));
  v.certificate_of_authenticity_length = n;
  for (std::size_t i = 0; i < n; ++i) {
    v.certificate_of_authenticity[i] = static_cast<std::uint8_t>(r.read_unsigned(8));
  }
}


// --- uavcan.protocol.param.* nested types ------------------------------------------------------

std::uint32_t float32_bits(float f) { return std::bit_cast<std::uint32_t>(f); }
float float32_from_bits(std::uint64_t b) { return std::bit_cast<float>(static_cast<std::uint32_t>(b)); }

void write_param_value(BitWriter& w, const ParamValue& v) {
  put_unsigned(w, static_cast<std::uint8_t>(v.tag), 3);
  switch (v.tag) {
    case ParamValue::Tag::kEmpty: break;
    case ParamValue::Tag::kInteger: w.write_signed(v.integer_value, 64); break;
    case ParamValue::Tag::kReal: w.write_unsigned(float32_bits(v.real_value), 32); break;
    case ParamValue::Tag::kBoolean: put_unsigned(w, v.boolean_value, 8); break;
    case ParamValue::Tag::kString: {
      const std::size_t n = std::min<std::size_t>(v.string_length, ParamValue::kMaxStringLength);
      put_unsigned(w, n, array_length_prefix_bits(ParamValue::kMaxStringLength));
      for (std::size_t i = 0; i < n; ++i) put_unsigned(w, static_cast<std::uint8_t>(v.string_value[i]), 8);
      break;
    }
  }
}
// False for a tag the union does not have (5..7) or a string longer than 128.
bool read_param_value(BitReader& r, ParamValue& v) {
  const auto tag = r.read_unsigned(3);
  if (tag > static_cast<std::uint8_t>(ParamValue::Tag::kString)) return false;
  v = ParamValue{};
  v.tag = static_cast<ParamValue::Tag>(tag);
  switch (v.tag) {
    case ParamValue::Tag::kEmpty: break;
    case ParamValue::Tag::kInteger: v.integer_value = r.read_signed(64); break;
    case ParamValue::Tag::kReal: v.real_value = float32_from_bits(r.read_unsigned(32)); break;
    case ParamValue::Tag::kBoolean: v.boolean_value = static_cast<std::uint8_t>(r.read_unsigned(8)); break;
    case ParamValue::Tag::kString: {
      const auto n = r.read_unsigned(array_length_prefix_bits(ParamValue::kMaxStringLength));
      if (n > ParamValue::kMaxStringLength) return false;
      v.string_length = static_cast<std::uint8_t>(n);
      for (std::size_t i = 0; i < n; ++i) v.string_value[i] = static_cast<char>(r.read_unsigned(8));
      break;
    }
  }
  return r.ok();
}

void write_numeric_value(BitWriter& w, const ParamNumericValue& v) {
  put_unsigned(w, static_cast<std::uint8_t>(v.tag), 2);
  if (v.tag == ParamNumericValue::Tag::kInteger) w.write_signed(v.integer_value, 64);
  if (v.tag == ParamNumericValue::Tag::kReal) w.write_unsigned(float32_bits(v.real_value), 32);
}
bool read_numeric_value(BitReader& r, ParamNumericValue& v) {
  const auto tag = r.read_unsigned(2);
  if (tag > static_cast<std::uint8_t>(ParamNumericValue::Tag::kReal)) return false;
  v = ParamNumericValue{};
  v.tag = static_cast<ParamNumericValue::Tag>(tag);
  if (v.tag == ParamNumericValue::Tag::kInteger) v.integer_value = r.read_signed(64);
  if (v.tag == ParamNumericValue::Tag::kReal) v.real_value = float32_from_bits(r.read_unsigned(32));
  return r.ok();
}

// The name: the tail array of both GetSet sides.
void write_param_name(BitWriter& w, const ParamName& n) {
  for (const char c : n.view()) put_unsigned(w, static_cast<std::uint8_t>(c), 8);
}
bool read_param_name(BitReader& r, ParamName& n) {
  std::size_t count = 0;
  if (!r.ok() || !tail_array_count(r, 8, ParamName::kMaxLength, count)) return false;
  n = ParamName{};
  n.length = static_cast<std::uint8_t>(count);
  for (std::size_t i = 0; i < count; ++i) n.text[i] = static_cast<char>(r.read_unsigned(8));
  return r.ok();
}

}  // namespace

// --- uavcan.equipment.esc.RawCommand: int14[<=20] cmd (tail array) ---------------------------

Payload<RawCommand::kMaxPayloadBytes> encode(const RawCommand& msg) {
  Payload<RawCommand::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  const std::size_t n = std::min<std::size_t>(msg.count, RawCommand::kMaxCommands);
  for (std::size_t i = 0; i < n; ++i) put_signed(w, msg.cmd[i], RawCommand::kCommandBits);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, RawCommand& out) {
  BitReader r(payload);
  std::size_t n = 0;
  if (!tail_array_count(r, RawCommand::kCommandBits, RawCommand::kMaxCommands, n)) return false;
  out.cmd.fill(0);
  out.count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.cmd[i] = static_cast<std::int16_t>(r.read_signed(RawCommand::kCommandBits));
  }
  return r.ok();
}

// --- uavcan.equipment.esc.RPMCommand: int18[<=20] rpm (tail array) ---------------------------

Payload<RPMCommand::kMaxPayloadBytes> encode(const RPMCommand& msg) {
  Payload<RPMCommand::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  const std::size_t n = std::min<std::size_t>(msg.count, RPMCommand::kMaxCommands);
  for (std::size_t i = 0; i < n; ++i) put_signed(w, msg.rpm[i], RPMCommand::kRpmBits);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, RPMCommand& out) {
  BitReader r(payload);
  std::size_t n = 0;
  if (!tail_array_count(r, RPMCommand::kRpmBits, RPMCommand::kMaxCommands, n)) return false;
  out.rpm.fill(0);
  out.count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.rpm[i] = static_cast<std::int32_t>(r.read_signed(RPMCommand::kRpmBits));
  }
  return r.ok();
}

// --- uavcan.equipment.esc.Status -------------------------------------------------------------

Payload<EscStatus::kMaxPayloadBytes> encode(const EscStatus& msg) {
  Payload<EscStatus::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.error_count, 32);
  put_float16(w, msg.voltage_v);
  put_float16(w, msg.current_a);
  put_float16(w, msg.temperature_k);
  put_signed(w, msg.rpm, 18);
  put_unsigned(w, msg.power_rating_pct, 7);
  put_unsigned(w, msg.esc_index, 5);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, EscStatus& out) {
  BitReader r(payload);
  out.error_count = static_cast<std::uint32_t>(r.read_unsigned(32));
  out.voltage_v = get_float16(r);
  out.current_a = get_float16(r);
  out.temperature_k = get_float16(r);
  out.rpm = static_cast<std::int32_t>(r.read_signed(18));
  out.power_rating_pct = static_cast<std::uint8_t>(r.read_unsigned(7));
  out.esc_index = static_cast<std::uint8_t>(r.read_unsigned(5));
  return fixed_size_ok(payload, EscStatus::kMaxPayloadBytes, r);
}

// --- uavcan.equipment.esc.StatusExtended -----------------------------------------------------

Payload<EscStatusExtended::kMaxPayloadBytes> encode(const EscStatusExtended& msg) {
  Payload<EscStatusExtended::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.input_pct, 7);
  put_unsigned(w, msg.output_pct, 7);
  put_signed(w, msg.motor_temperature_degc, 9);
  put_unsigned(w, msg.motor_angle_deg, 9);
  put_unsigned(w, msg.status_flags, 19);
  put_unsigned(w, msg.esc_index, 5);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, EscStatusExtended& out) {
  BitReader r(payload);
  out.input_pct = static_cast<std::uint8_t>(r.read_unsigned(7));
  out.output_pct = static_cast<std::uint8_t>(r.read_unsigned(7));
  out.motor_temperature_degc = static_cast<std::int16_t>(r.read_signed(9));
  out.motor_angle_deg = static_cast<std::uint16_t>(r.read_unsigned(9));
  out.status_flags = static_cast<std::uint32_t>(r.read_unsigned(19));
  out.esc_index = static_cast<std::uint8_t>(r.read_unsigned(5));
  return fixed_size_ok(payload, EscStatusExtended::kMaxPayloadBytes, r);
}

// --- uavcan.protocol.NodeStatus --------------------------------------------------------------

Payload<NodeStatus::kMaxPayloadBytes> encode(const NodeStatus& msg) {
  Payload<NodeStatus::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  write_node_status(w, msg);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, NodeStatus& out) {
  BitReader r(payload);
  read_node_status(r, out);
  return fixed_size_ok(payload, NodeStatus::kMaxPayloadBytes, r);
}

// --- uavcan.protocol.GlobalTimeSync: truncated uint56 ----------------------------------------

Payload<GlobalTimeSync::kMaxPayloadBytes> encode(const GlobalTimeSync& msg) {
  Payload<GlobalTimeSync::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  w.write_unsigned(msg.previous_transmission_timestamp_usec, 56);  // truncated: low 56 bits
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, GlobalTimeSync& out) {
  BitReader r(payload);
  out.previous_transmission_timestamp_usec = r.read_unsigned(56);
  return fixed_size_ok(payload, GlobalTimeSync::kMaxPayloadBytes, r);
}

// --- uavcan.protocol.GetNodeInfo -------------------------------------------------------------

Payload<1> encode(const GetNodeInfoRequest&) { return {}; }

bool decode(std::span<const std::uint8_t> payload, GetNodeInfoRequest&) { return payload.empty(); }

Payload<GetNodeInfoResponse::kMaxPayloadBytes> encode(const GetNodeInfoResponse& msg) {
  Payload<GetNodeInfoResponse::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  write_node_status(w, msg.status);
  write_software_version(w, msg.software_version);
  write_hardware_version(w, msg.hardware_version);
  const std::size_t n = std::min<std::size_t>(msg.name_length, GetNodeInfoResponse::kMaxNameLength);
  for (std::size_t i = 0; i < n; ++i) put_unsigned(w, static_cast<std::uint8_t>(msg.name[i]), 8);  // tail array
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, GetNodeInfoResponse& out) {
  BitReader r(payload);
  read_node_status(r, out.status);
  read_software_version(r, out.software_version);
  read_hardware_version(r, out.hardware_version);
  if (!r.ok()) return false;
  std::size_t n = 0;
  if (!tail_array_count(r, 8, GetNodeInfoResponse::kMaxNameLength, n)) return false;
  out.name.fill('\0');
  out.name_length = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) out.name[i] = static_cast<char>(r.read_unsigned(8));
  return r.ok();
}

// --- uavcan.protocol.param.GetSet --------------------------------------------------------------

Payload<ParamGetSetRequest::kMaxPayloadBytes> encode(const ParamGetSetRequest& msg) {
  Payload<ParamGetSetRequest::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.index, 13);
  write_param_value(w, msg.value);
  write_param_name(w, msg.name);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, ParamGetSetRequest& out) {
  BitReader r(payload);
  out.index = static_cast<std::uint16_t>(r.read_unsigned(13));
  return read_param_value(r, out.value) && read_param_name(r, out.name);
}

Payload<ParamGetSetResponse::kMaxPayloadBytes> encode(const ParamGetSetResponse& msg) {
  Payload<ParamGetSetResponse::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  w.write_unsigned(0, 5);  // void5
  write_param_value(w, msg.value);
  w.write_unsigned(0, 5);
  write_param_value(w, msg.default_value);
  w.write_unsigned(0, 6);  // void6
  write_numeric_value(w, msg.max_value);
  w.write_unsigned(0, 6);
  write_numeric_value(w, msg.min_value);
  write_param_name(w, msg.name);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, ParamGetSetResponse& out) {
  BitReader r(payload);
  r.read_unsigned(5);
  if (!read_param_value(r, out.value)) return false;
  r.read_unsigned(5);
  if (!read_param_value(r, out.default_value)) return false;
  r.read_unsigned(6);
  if (!read_numeric_value(r, out.max_value)) return false;
  r.read_unsigned(6);
  return read_numeric_value(r, out.min_value) && read_param_name(r, out.name);
}

// --- uavcan.protocol.param.ExecuteOpcode -------------------------------------------------------

Payload<ParamExecuteOpcodeRequest::kMaxPayloadBytes> encode(const ParamExecuteOpcodeRequest& msg) {
  Payload<ParamExecuteOpcodeRequest::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.opcode, 8);
  put_signed(w, msg.argument, 48);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, ParamExecuteOpcodeRequest& out) {
  BitReader r(payload);
  out.opcode = static_cast<std::uint8_t>(r.read_unsigned(8));
  out.argument = r.read_signed(48);
  return fixed_size_ok(payload, ParamExecuteOpcodeRequest::kMaxPayloadBytes, r);
}

Payload<ParamExecuteOpcodeResponse::kMaxPayloadBytes> encode(const ParamExecuteOpcodeResponse& msg) {
  Payload<ParamExecuteOpcodeResponse::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_signed(w, msg.argument, 48);
  put_unsigned(w, msg.ok ? 1 : 0, 1);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, ParamExecuteOpcodeResponse& out) {
  BitReader r(payload);
  out.argument = r.read_signed(48);
  out.ok = r.read_unsigned(1) != 0;
  return fixed_size_ok(payload, ParamExecuteOpcodeResponse::kMaxPayloadBytes, r);
}

// --- uavcan.protocol.RestartNode ---------------------------------------------------------------

Payload<RestartNodeRequest::kMaxPayloadBytes> encode(const RestartNodeRequest& msg) {
  Payload<RestartNodeRequest::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.magic_number, 40);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, RestartNodeRequest& out) {
  BitReader r(payload);
  out.magic_number = r.read_unsigned(40);
  return fixed_size_ok(payload, RestartNodeRequest::kMaxPayloadBytes, r);
}

Payload<RestartNodeResponse::kMaxPayloadBytes> encode(const RestartNodeResponse& msg) {
  Payload<RestartNodeResponse::kMaxPayloadBytes> p;
  BitWriter w(p.bytes);
  put_unsigned(w, msg.ok ? 1 : 0, 1);
  return finish(w, p);
}

bool decode(std::span<const std::uint8_t> payload, RestartNodeResponse& out) {
  BitReader r(payload);
  out.ok = r.read_unsigned(1) != 0;
  return fixed_size_ok(payload, RestartNodeResponse::kMaxPayloadBytes, r);
}

}  // namespace hil::can
