#include "hil/logs/csv_export.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "CanFramesPubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/decoders.hpp"

namespace hil::logs {

namespace {

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string s;
  for (const std::string& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

// RFC 4180 quoting for the rare text cell.
void append_csv_field(std::string& line, const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) {
    line += field;
    return;
  }
  line += '"';
  for (char c : field) {
    if (c == '"') line += '"';
    line += c;
  }
  line += '"';
}

void append_hex(std::string& line, std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  for (std::uint8_t b : bytes) {
    line += kDigits[b >> 4];
    line += kDigits[b & 0xF];
  }
}

}  // namespace

ExportPlan plan_export(const std::string& log_path, const std::string& topic, ExportFormat format) {
  ExportPlan plan;
  plan.log_path = log_path;
  plan.topic = topic;
  plan.format = format;

  RunLogReader reader;
  reader.open(log_path);
  std::map<std::uint16_t, std::string> schema_names;  // every topic, for the error message
  std::map<std::uint16_t, std::string> types;         // ids of `topic` -> type name
  std::size_t width = 0;
  Record record;
  DecodedRow row;
  while (reader.next(record)) {
    if (const auto* schema = std::get_if<SchemaRecord>(&record.body)) {
      schema_names[schema->topic_id] = schema->topic_name;
      if (schema->topic_name == topic) types[schema->topic_id] = schema->type_name;
    } else if (const auto* data = std::get_if<DataRecord>(&record.body)) {
      const auto it = types.find(data->topic_id);
      if (it == types.end()) continue;
      ++plan.samples;
      if (format != ExportFormat::kCsv) continue;
      if (const Decoder* decoder = find_decoder(it->second); decoder != nullptr && decoder->decode(data->payload, row)) {
        width = std::max(width, row.width);
      }
    }
  }
  if (types.empty()) {
    std::set<std::string> names;
    for (const auto& [id, name] : schema_names) names.insert(name);
    throw LogError("run log '" + log_path + "' has no topic '" + topic +
                   "' (topics: " + (names.empty() ? std::string("none") : join({names.begin(), names.end()}, ", ")) + ")");
  }
  std::set<std::string> type_names;
  for (const auto& [id, type] : types) {
    plan.topic_ids.push_back(id);
    type_names.insert(type);
  }
  plan.type_name = join({type_names.begin(), type_names.end()}, " + ");
  if (format == ExportFormat::kRawHex) {
    plan.columns = {"payload_hex"};
    return plan;
  }
  if (format == ExportFormat::kCandump) {
    if (plan.type_name != "hil::msg::CanFrameBatch") {
      throw LogError("--candump needs a topic of type hil::msg::CanFrameBatch (hil/can_frames of a HIL run); topic '" + topic +
                     "' in run log '" + log_path + "' is " + plan.type_name);
    }
    return plan;
  }
  if (type_names.size() > 1) {
    throw LogError("topic '" + topic + "' in run log '" + log_path + "' changed type (" + plan.type_name +
                   "): export it with --raw");
  }
  const Decoder* decoder = find_decoder(plan.type_name);
  if (decoder == nullptr) {
    throw LogError("no CSV decoder for type '" + plan.type_name + "' of topic '" + topic +
                   "' (decoders: " + join(decoder_type_names(), ", ") + "); use --raw for the serialized bytes");
  }
  plan.columns = decoder->columns(width);
  return plan;
}

namespace {
// candump -L: "(seconds.microseconds) interface ID#DATA", ids in 8 hex digits for 29 bits.
ExportResult write_candump(const ExportPlan& plan, std::ostream& out) {
  ExportResult result;
  RunLogReader reader;
  reader.open(plan.log_path);
  Record record;
  hil::msg::CanFrameBatchPubSubType type;
  hil::msg::CanFrameBatch batch;
  char buf[64];
  while (reader.next(record)) {
    const auto* data = std::get_if<DataRecord>(&record.body);
    if (data == nullptr || std::find(plan.topic_ids.begin(), plan.topic_ids.end(), data->topic_id) == plan.topic_ids.end()) {
      continue;
    }
    if (!deserialize_sample(type, data->payload, batch)) {
      ++result.undecodable_samples;
      continue;
    }
    // In the order the bridge's socket received them (the bus order), stamps never going back.
    for (const hil::msg::CanFrame& f : batch.frames()) {
      std::snprintf(buf, sizeof buf, f.extended() ? "(%llu.%06llu) vcan0 %08X#" : "(%llu.%06llu) vcan0 %03X#",
                    static_cast<unsigned long long>(f.timestamp_us() / 1000000),
                    static_cast<unsigned long long>(f.timestamp_us() % 1000000), f.id() & (f.extended() ? 0x1FFFFFFFu : 0x7FFu));
      std::string line = buf;
      for (int i = 0; i < f.len() && i < 8; ++i) {
        std::snprintf(buf, sizeof buf, "%02X", f.data()[static_cast<size_t>(i)]);
        line += buf;
      }
      out << line << '\n';
      ++result.rows;
    }
  }
  result.read = reader.stats();
  return result;
}
}  // namespace

ExportResult write_export(const ExportPlan& plan, std::ostream& out) {
  if (plan.format == ExportFormat::kCandump) return write_candump(plan, out);
  ExportResult result;
  const Decoder* decoder = plan.format == ExportFormat::kCsv ? find_decoder(plan.type_name) : nullptr;
  std::string line = "recv_time_ns,source_time_ns,record_seq";
  for (const std::string& c : plan.columns) line += "," + c;
  line += '\n';
  out << line;

  RunLogReader reader;
  reader.open(plan.log_path);
  Record record;
  DecodedRow row;
  while (reader.next(record)) {
    const auto* data = std::get_if<DataRecord>(&record.body);
    if (data == nullptr || std::find(plan.topic_ids.begin(), plan.topic_ids.end(), data->topic_id) == plan.topic_ids.end()) {
      continue;
    }
    line.clear();
    line += std::to_string(data->recv_time_ns) + ',' + std::to_string(data->source_time_ns) + ',' + std::to_string(data->seq);
    if (decoder == nullptr) {
      line += ',';
      append_hex(line, data->payload);
    } else {
      if (!decoder->decode(data->payload, row)) {
        ++result.undecodable_samples;
        continue;
      }
      // Pad samples with shorter sequences than the widest one: empty cells.
      for (std::size_t k = 0; k < plan.columns.size(); ++k) {
        line += ',';
        if (k < row.cells.size()) append_csv_field(line, format_cell(row.cells[k]));
      }
    }
    line += '\n';
    out << line;
    ++result.rows;
  }
  result.read = reader.stats();
  return result;
}

}  // namespace hil::logs
