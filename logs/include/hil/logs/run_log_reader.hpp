// RunLogReader: reads a run log record by record in file order, verifying every CRC.
// Damaged or truncated regions are skipped: the reader resynchronises at the next intact
// record (found by scanning for a record header whose own CRC checks, e.g. the next SYNC
// marker) and reports what it skipped in ReadStats. It never throws after open() and
// terminates on arbitrary bytes.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hil/logs/format.hpp"

namespace hil::logs {

struct DamagedRegion {
  std::uint64_t offset = 0;  // first skipped byte
  std::uint64_t length_bytes = 0;
  std::uint64_t approx_records_lost = 0;
  bool records_lost_exact = false;  // counted from the record counts of the next SYNC marker
  std::string reason;               // what was wrong at `offset`
};

struct ReadStats {
  std::uint64_t records = 0;  // intact records returned by next()
  std::uint64_t schema_records = 0;
  std::uint64_t data_records = 0;
  std::uint64_t event_records = 0;
  std::uint64_t sync_records = 0;
  std::uint64_t session_records = 0;
  std::uint64_t index_records = 0;
  std::uint64_t attachment_records = 0;
  std::uint64_t unknown_records = 0;  // intact but of an unknown type (newer writer): skipped
  std::uint64_t chunks = 0;           // intact CHUNK records opened (format 1.2)
  std::uint64_t chunk_bytes = 0;      // their size in the file (framing included)
  std::uint64_t chunk_raw_bytes = 0;  // the records they hold, uncompressed
  std::uint64_t bytes_skipped = 0;
  std::uint64_t damaged_region_count = 0;
  std::uint64_t approx_records_lost = 0;
  std::vector<DamagedRegion> damaged;  // the first kMaxStoredRegions regions
  bool header_damaged = false;         // magic fine, rest of the file header unusable
  bool truncated_tail = false;         // the last damaged region runs to the end of the file
  bool index_present = false;          // intact INDEX + trailer at the end: the log was closed cleanly
};

class RunLogReader {
 public:
  static constexpr std::size_t kMaxStoredRegions = 1000;

  RunLogReader();
  ~RunLogReader();
  RunLogReader(const RunLogReader&) = delete;
  RunLogReader& operator=(const RunLogReader&) = delete;

  // Throws LogError naming the path: missing/unreadable file, not a run log (bad magic),
  // unsupported major version.
  void open(const std::string& path);

  // Next intact record in file order; false at the end of the file. A DataRecord's payload
  // points into the reader's buffer and is valid until the next call.
  bool next(Record& record);

  // Continue reading at `offset`, which should be a record start (e.g. a SYNC offset from
  // index()); a wrong offset is just damage to resynchronise from.
  void seek(std::uint64_t offset);

  const std::string& path() const;
  const FileHeader& header() const;
  std::uint64_t file_size_bytes() const;
  // The INDEX footer of a cleanly closed log (an optimisation: next() does not need it).
  const std::optional<IndexRecord>& index() const;
  const ReadStats& stats() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace hil::logs
