// Helpers shared by the run log tests: temp dirs, record fingerprints, file bytes.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include "hil/logs/run_log_reader.hpp"
#include "hil/logs/run_log_writer.hpp"

namespace hil::logs::test {

// A fresh directory under $TMPDIR, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "hil_logs_test_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Always a fresh file: rewriting one in place with O_TRUNC makes ext4 flush it on every close
// (auto_da_alloc), which turns the loops of these tests from I/O-free into disk-bound.
inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}
inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  write_bytes(path, bytes, bytes.size());
}

inline std::string hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : bytes) {
    s += kDigits[b >> 4];
    s += kDigits[b & 0xF];
  }
  return s;
}

// Content of a record as a string, for exact comparisons (offsets excluded).
inline std::string fingerprint(const Record& r) {
  if (const auto* s = std::get_if<SchemaRecord>(&r.body)) {
    return "SCHEMA " + std::to_string(s->topic_id) + " " + s->topic_name + " " + s->type_name + " " + s->definition;
  }
  if (const auto* d = std::get_if<DataRecord>(&r.body)) {
    return "DATA " + std::to_string(d->topic_id) + " " + std::to_string(d->recv_time_ns) + " " +
           std::to_string(d->source_time_ns) + " " + std::to_string(d->seq) + " " + hex(d->payload);
  }
  if (const auto* e = std::get_if<EventRecord>(&r.body)) {
    return "EVENT " + std::to_string(e->recv_time_ns) + " " + std::to_string(e->source_time_ns) + " " + to_string(e->severity) +
           " " + e->source_node + " " + e->text;
  }
  if (const auto* s = std::get_if<SyncRecord>(&r.body)) {
    return "SYNC " + std::to_string(s->session_id) + " " + std::to_string(s->session_record_count);
  }
  if (const auto* s = std::get_if<SessionRecord>(&r.body)) {
    return "SESSION " + std::to_string(s->session_id) + " " + std::to_string(static_cast<int>(s->start));
  }
  return "INDEX";
}

struct ReadAll {
  std::vector<std::string> records;   // fingerprints
  std::vector<std::uint64_t> begins;  // file offset of each record (of its chunk, in 1.2 chunks)
  std::vector<std::uint64_t> ends;    // end offset of each record (of its chunk)
  ReadStats stats;
};

inline ReadAll read_all(const std::string& path) {
  RunLogReader reader;
  reader.open(path);
  ReadAll all;
  Record r;
  while (reader.next(r)) {
    all.records.push_back(fingerprint(r));
    all.begins.push_back(r.offset);
    all.ends.push_back(r.offset + r.size_bytes);
  }
  all.stats = reader.stats();
  return all;
}

// Deterministic sample bytes for record k (varying length, like CDR of sequences).
inline std::vector<std::uint8_t> sample_bytes(std::uint32_t k) {
  std::vector<std::uint8_t> b(16 + (k * 7) % 96);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(k * 31 + i * 7);
  return b;
}

// Every record framed on its own (zstd_level 0: the 1.1 layout), so damage costs single records.
inline WriterConfig test_config() {
  WriterConfig c;
  c.background_flush = false;  // deterministic files
  c.fsync_on_close = false;    // tests need no durability against power loss
  c.zstd_level = 0;
  return c;
}

// Format 1.2 chunks (the recorder's default) of at most `chunk_bytes`.
inline WriterConfig chunked_config(std::size_t chunk_bytes) {
  WriterConfig c = test_config();
  c.zstd_level = WriterConfig{}.zstd_level;
  c.chunk_bytes = chunk_bytes;
  return c;
}

}  // namespace hil::logs::test
