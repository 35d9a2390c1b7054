// RunLogWriter: the recorder's side of the run log (append-only, one file per run).
//
// Records are encoded into a memory buffer and written to the file at least every
// `flush_interval` of wall time or every `flush_bytes` (whichever comes first), so a
// recorder killed at any moment loses at most the last unflushed fraction of a second.
// With the background flusher (default) write() never makes a system call: the flusher
// swaps the buffer out and writes it without holding the lock writers take.
// Format 1.2 (zstd_level > 0, default): records are grouped into CHUNK records of at most
// `chunk_bytes`, each behind its SYNC marker; a chunk ends at every flush and the flusher
// compresses it (write() only copies bytes). zstd_level 0 frames every record on its own
// with SYNC markers every `sync_interval_bytes` / `sync_interval` (the 1.1 layout), as does
// an append to a 1.0/1.1 file. close() writes the INDEX and trailer.
//
// Thread-safe: DDS listeners of different topics may call write() concurrently.
// Only open() throws; the hot path (write, write_event, flush) returns false and counts.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hil/logs/format.hpp"

struct ZSTD_CCtx_s;  // zstd.h's compression context

namespace hil::logs {

struct WriterConfig {
  std::chrono::milliseconds flush_interval{100};  // max age of buffered data
  std::size_t flush_bytes = 64 * 1024;            // flush when this much is buffered (with chunks: chunk_bytes)
  std::size_t sync_interval_bytes = 64 * 1024;    // SYNC marker at least this often...
  std::chrono::milliseconds sync_interval{100};   // ...and this often while data flows
  std::size_t max_buffer_bytes = 64u << 20;       // beyond this (disk stalled) records are dropped
  bool background_flush = true;                   // false: write() itself flushes when due (no thread)
  bool fsync_on_flush = false;                    // survive power loss too, not only a crash (slower)
  bool fsync_on_close = true;                     // make the clean close (index + trailer) durable
  // Compression (format 1.2 chunks). Level and size measured on the default drill's log
  // (docs/log-compression.md): level 3 at 256 KiB; level 6 saves 4 % more for twice the CPU.
  int zstd_level = 3;                 // 1..19; 0: no chunks (every record framed on its own)
  std::size_t chunk_bytes = 256 * 1024;  // uncompressed bytes per chunk at most (<= 64 MiB)
};

enum class OpenMode {
  kCreateNew,  // fail if the file exists
  kOverwrite,  // replace an existing file
  kAppend,     // continue an existing log (a restarted recorder), or create it
};

struct WriterStats {
  std::uint64_t records_written = 0;  // accepted into the buffer
  std::uint64_t bytes_written = 0;    // reached the file
  std::uint64_t flushes = 0;
  std::uint64_t sync_markers = 0;
  std::uint64_t rejected_records = 0;  // bad topic id, too large, writer not open
  std::uint64_t dropped_records = 0;   // buffer full because the file could not be written
  std::uint64_t io_errors = 0;
  int last_errno = 0;
  std::uint64_t chunks = 0;              // CHUNK records written (format 1.2)
  std::uint64_t chunk_raw_bytes = 0;     // their contents before compression
  std::uint64_t chunk_record_bytes = 0;  // their size in the file (framing included)
};

// What open() found when it appended to an existing log.
struct AppendInfo {
  bool appended = false;  // false: a new file was started
  bool previous_clean_close = false;
  std::uint64_t truncated_bytes = 0;   // partial tail cut off before appending
  std::uint64_t previous_records = 0;  // intact records already in the file
  std::uint64_t previous_damaged_regions = 0;
  std::uint32_t session_id = 0;
  std::vector<std::string> attachments;  // names of the ATTACHMENT records already in the file
};

class RunLogWriter {
 public:
  explicit RunLogWriter(WriterConfig config = {});
  ~RunLogWriter();  // close()s
  RunLogWriter(const RunLogWriter&) = delete;
  RunLogWriter& operator=(const RunLogWriter&) = delete;

  // Opens (and for kAppend: recovers) the log. Throws LogError naming the path: cannot
  // create/open, exists (kCreateNew), locked by another writer, not a run log (kAppend).
  AppendInfo open(const std::string& path, const std::string& label, OpenMode mode = OpenMode::kCreateNew);

  // Registers a topic and writes its SCHEMA record. Returns the id of an existing topic with
  // the same name and type (so an appending recorder gets its previous ids back), or
  // kInvalidTopicId if the writer is not open or a string is too long.
  std::uint16_t add_topic(std::string_view topic_name, std::string_view type_name, std::string_view definition);

  // Hot path. `sample` is the serialized sample (encapsulation + CDR).
  bool write(std::uint16_t topic_id, std::int64_t recv_time_ns, std::int64_t source_time_ns, std::uint32_t seq,
             std::span<const std::uint8_t> sample);
  bool write_event(std::int64_t recv_time_ns, std::int64_t source_time_ns, Severity severity, std::string_view source_node,
                   std::string_view text);

  // Carries a named document in the log (format 1.1 ATTACHMENT), e.g. the run's config.yaml.
  // False (and counted as rejected) if the writer is not open or name/content are too long.
  bool attach(std::string_view name, std::string_view content);

  bool flush();
  // Writes INDEX + trailer and closes. False if anything could not be written.
  bool close();

  bool is_open() const;
  const std::string& path() const { return path_; }
  WriterStats stats() const;

 private:
  struct TopicState {
    bool defined = false;  // has a schema (ids seen only in data of a damaged file are reserved)
    bool schema_in_session = false;
    SchemaRecord schema;
    TopicIndexEntry totals;
  };
  using Clock = std::chrono::steady_clock;
  // Records staged for one chunk (or one record too large for a chunk, written framed).
  struct StagedChunk {
    std::size_t begin = 0;  // offset of its first inner record in the staged bytes
    std::uint32_t records = 0;
    bool plain = false;
    SyncRecord sync;  // the marker before it (not for a plain record)
  };

  void open_file(const std::string& path, OpenMode mode);
  void start_new_file(const std::string& label, std::uint64_t truncated_bytes);
  void recover_for_append(std::uint64_t file_size, const std::string& label, AppendInfo& info);
  void start_session(SessionStart start, const std::string& label, std::uint64_t truncated_bytes, std::uint64_t previous_records);
  template <typename PutPayload>
  bool append_record_locked(RecordType type, std::size_t payload_bytes, PutPayload put_payload);
  template <typename PutPayload>
  bool stage_record_locked(RecordType type, std::size_t payload_bytes, PutPayload put_payload);
  void start_chunk_locked(bool plain);
  void seal_chunks_io_locked();
  void seal_one_io_locked(const StagedChunk& chunk, std::span<const std::uint8_t> raw);
  bool write_pending_io_locked(int fd);
  void maybe_sync_locked(Clock::time_point now);
  void emit_sync_locked(Clock::time_point now);
  void emit_schema_locked(TopicState& topic);
  bool flush_due_locked(Clock::time_point now) const;
  std::size_t flush_threshold_bytes() const;
  void after_append(bool flush_now, bool wake_flusher);
  bool write_out_io_locked();
  IndexRecord build_index_locked() const;
  void close_fd_io_locked();
  void flusher_loop();
  void stop_flusher();

  const WriterConfig config_;  // chunk_bytes and zstd_level clamped
  // Lock order: io_mutex_ (file writes, pending_), then mutex_ (everything else).
  std::mutex io_mutex_;
  mutable std::mutex mutex_;
  std::condition_variable flusher_cv_;
  std::thread flusher_;
  bool stop_flusher_ = false;

  std::string path_;
  int fd_ = -1;
  bool closing_ = false;                  // INDEX written: no more records
  std::vector<std::uint8_t> buffer_;      // records not yet handed to the file
  std::vector<std::uint8_t> pending_;     // handed over, not yet written (kept on I/O errors)
  std::uint64_t buffer_file_offset_ = 0;  // file offset of buffer_[0]
  Clock::time_point oldest_unflushed_{};

  std::uint32_t session_id_ = 0;
  std::uint32_t session_count_ = 0;
  std::uint64_t session_records_ = 0;
  std::uint64_t records_since_sync_ = 0;
  std::uint64_t bytes_since_sync_ = 0;
  Clock::time_point last_sync_{};
  std::int64_t max_source_time_ns_ = kNoTime;

  std::vector<TopicState> topics_;  // by id
  std::uint64_t event_count_ = 0;
  std::vector<SyncIndexEntry> syncs_;
  WriterStats stats_;

  // Format 1.2 chunks: buffer_ holds inner records, staged_ where each chunk starts; the
  // write-out swaps both into sealing_*, compresses them into pending_ and writes.
  bool chunked_ = false;
  std::vector<StagedChunk> staged_;
  std::vector<StagedChunk> sealing_;
  std::vector<std::uint8_t> sealing_raw_;
  std::vector<SyncIndexEntry> sealed_syncs_;  // of the chunks being sealed (flusher's own)
  std::uint64_t sealed_chunk_bytes_ = 0;
  std::uint64_t pending_end_offset_ = 0;  // file offset just after pending_ (chunk mode)
  ZSTD_CCtx_s* zstd_ = nullptr;
};

// Clocks for the recorder: receive times on the monotonic clock (comparable across a
// recorder restart on the same boot), wall time for the header and session records.
std::int64_t monotonic_now_ns();
std::int64_t wall_now_ns();

}  // namespace hil::logs
