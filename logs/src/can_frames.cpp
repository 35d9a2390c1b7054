#include "hil/logs/can_frames.hpp"

#include <algorithm>
#include <set>

#include "CanFramesPubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::logs {

CanFramesSummary summarize_can_frames(const std::string& log_path, const std::string& topic) {
  CanFramesSummary s;
  RunLogReader reader;
  reader.open(log_path);
  std::set<std::uint16_t> ids;
  hil::msg::CanFrameBatchPubSubType type;
  hil::msg::CanFrameBatch batch;
  bool have_seq = false;
  std::uint32_t last_seq = 0;
  std::uint64_t process_not_recorded = 0, last_stamp = 0;
  Record record;
  while (reader.next(record)) {
    if (const auto* schema = std::get_if<SchemaRecord>(&record.body)) {
      if (schema->topic_name == topic && schema->type_name == "hil::msg::CanFrameBatch") ids.insert(schema->topic_id);
      continue;
    }
    const auto* data = std::get_if<DataRecord>(&record.body);
    if (data == nullptr || ids.count(data->topic_id) == 0) continue;
    s.present = true;
    ++s.batches;
    if (!deserialize_sample(type, data->payload, batch)) {
      ++s.undecodable_batches;
      continue;
    }
    if (!have_seq || batch.seq() <= last_seq) {  // the first batch of a bridge process
      ++s.bridge_processes;
      s.frames_not_recorded += process_not_recorded;
      process_not_recorded = 0;
      s.batches_missing += batch.seq();  // its batches before this one
    } else {
      s.batches_missing += batch.seq() - last_seq - 1;
    }
    have_seq = true;
    last_seq = batch.seq();
    process_not_recorded = std::max<std::uint64_t>(process_not_recorded, batch.frames_not_recorded());
    for (const hil::msg::CanFrame& f : batch.frames()) {
      if (f.timestamp_us() < last_stamp) ++s.stamps_backwards;
      last_stamp = f.timestamp_us();
      ++s.frames;
    }
  }
  s.frames_not_recorded += process_not_recorded;
  return s;
}

}  // namespace hil::logs
