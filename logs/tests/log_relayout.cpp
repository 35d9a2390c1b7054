// log_relayout IN OUT MINOR: writes the records of run log IN again into OUT in the layout of
// format 1.MINOR (MINOR 0, 1 or 2): 1.2 with chunks, as the recorder writes; 1.1 framed
// record by record (zstd_level 0, the 1.1 layout), its header saying 1.1; 1.0 the same
// without ATTACHMENT records (1.1 added them). The records keep their times, sequence numbers
// and bytes; the file gets one writer session of its own (SESSION/SYNC/INDEX are the
// writer's). A test tool: python/tests reads the same real run in every version with it.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <zlib.h>

#include "hil/logs/run_log_reader.hpp"
#include "hil/logs/run_log_writer.hpp"

namespace {

using namespace hil::logs;

// Copies every SCHEMA, DATA, EVENT (and for minor >= 1 ATTACHMENT) record into `w`.
void copy_records(const std::string& in, RunLogWriter& w, int minor) {
  RunLogReader r;
  r.open(in);
  std::map<std::uint16_t, std::uint16_t> ids;  // IN's topic id -> OUT's
  Record rec;
  while (r.next(rec)) {
    if (const auto* s = std::get_if<SchemaRecord>(&rec.body)) {
      ids[s->topic_id] = w.add_topic(s->topic_name, s->type_name, s->definition);
    } else if (const auto* d = std::get_if<DataRecord>(&rec.body)) {
      if (const auto it = ids.find(d->topic_id); it != ids.end()) {
        w.write(it->second, d->recv_time_ns, d->source_time_ns, d->seq, d->payload);
      }
    } else if (const auto* e = std::get_if<EventRecord>(&rec.body)) {
      w.write_event(e->recv_time_ns, e->source_time_ns, e->severity, e->source_node, e->text);
    } else if (const auto* a = std::get_if<AttachmentRecord>(&rec.body); a != nullptr && minor >= 1) {
      w.attach(a->name, a->content);
    }
  }
}

// The header's minor version set to `minor`, its CRC recomputed (FORMAT.md "File header").
void set_minor(const std::string& path, int minor) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  std::vector<unsigned char> head(4096);
  f.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head[10] = static_cast<unsigned char>(minor);
  const std::uint32_t hb = head[12] | head[13] << 8 | head[14] << 16 | static_cast<std::uint32_t>(head[15]) << 24;
  const auto crc = static_cast<std::uint32_t>(::crc32(0, head.data(), hb - 4));
  for (int k = 0; k < 4; ++k) head[hb - 4 + static_cast<std::uint32_t>(k)] = static_cast<unsigned char>(crc >> (8 * k));
  f.clear();
  f.seekp(0);
  f.write(reinterpret_cast<const char*>(head.data()), hb);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || std::string(argv[3]).find_first_not_of("012") != std::string::npos || std::string(argv[3]).size() != 1) {
    std::fprintf(stderr, "usage: log_relayout IN OUT MINOR (MINOR: 0, 1 or 2)\n");
    return 2;
  }
  const int minor = std::atoi(argv[3]);
  try {
    WriterConfig config;
    config.background_flush = false;
    if (minor < 2) config.zstd_level = 0;
    RunLogWriter w(config);
    w.open(argv[2], "relayout of " + std::string(argv[1]), OpenMode::kOverwrite);
    copy_records(argv[1], w, minor);
    if (!w.close()) throw LogError(std::string("cannot write '") + argv[2] + "'");
    if (minor < 2) set_minor(argv[2], minor);
  } catch (const LogError& e) {
    std::fprintf(stderr, "log_relayout: %s\n", e.what());
    return 2;
  }
  return 0;
}
