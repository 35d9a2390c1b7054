// `hil reproduce`: every result of the three seed papers that this project can recompute, side
// by side with the paper's value (docs/reproduce.md). A row says where the result stands in the
// paper (seed, section, equation, table or figure), the paper's value as the text gives it, ours,
// how ours was obtained (the command), the tolerance, and `agrees` or `differs` with the measured
// reason. Fast rows are analysis and equations (milliseconds, run by the unit test); flight rows
// fly real drills and manoeuvres on the lockstep SIL lane (seconds each).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/postrun/html.hpp"

namespace hil::reproduce {

struct Row {
  std::string id;           // e.g. "000-prop5"
  std::string seed;         // "000", "001", "003"
  std::string title;        // what the result is
  std::string source;       // where it stands: section, equation, table or figure
  std::string paper_value;  // as the paper states it (quoted where a sentence says it)
  std::string our_value;
  std::string command;      // how ours is obtained (a command a user can run)
  std::string tolerance;
  bool agrees = false;
  std::string reason;       // why it differs (measured), or what the agreement rests on
  nlohmann::json data;      // machine-readable values (paper and ours), per row kind
  std::vector<postrun::Plot> plots;  // flight rows: our trajectory over the paper's values
  std::vector<postrun::Mark> marks;
  std::vector<std::string> run_dirs;  // flights this row flew
  std::string verdict() const { return agrees ? "agrees" : "differs"; }
};

enum class RowKind { kFast, kFlight };

struct Context {
  std::string airframes_dir;  // shipped airframes/
  std::string drills_dir;     // shipped drills/
  std::string run_dir;        // where flight rows put their runs (a directory per flight)
  bool quiet = true;          // no progress line of the flights
};

struct RowDef {
  std::string id;
  RowKind kind;
  std::string title;
  std::function<Row(const Context&)> compute;  // throws std::exception on an input it cannot use
};

// Every row, fast ones first; `search` adds the bounded gain/delay search of the Y-hexarotor
// figure (seed 000 Sec. VII), which flies a few more drills.
std::vector<RowDef> all_rows(bool search);
std::vector<RowDef> fast_rows();
std::vector<RowDef> flight_rows(bool search);

nlohmann::json to_json(const Row& r);
// reproduce.json: {"rows": [...], "agree": n, "differ": m}.
nlohmann::json rows_json(const std::vector<Row>& rows);
// reproduce.html: self-contained, offline (inline SVG plots).
std::string render_reproduce_html(const std::vector<Row>& rows);
// The terminal table.
std::string rows_table(const std::vector<Row>& rows);

}  // namespace hil::reproduce
