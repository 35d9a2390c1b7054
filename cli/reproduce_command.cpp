#include "reproduce_command.hpp"

#include <chrono>
#include <fstream>
#include <iostream>

#include "hil/launch/prepare.hpp"
#include "hil/reproduce/rows.hpp"

namespace hil::cli {

void add_reproduce_command(CLI::App& app, ReproduceOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Recompute every result of the three seed papers this project can (seed 000 Props. 5-8, Table II,\n"
      "eqs. 40-44, Fig. 9, Sec. VII; thesis eq. 7.3 and Sec. 7.3; seed 003 eq. 6 and the energy of Sec. IV)\n"
      "and set each beside the paper's value: where it stands, ours, the command, the tolerance, and\n"
      "agrees / differs with the measured reason. Flight rows fly lockstep SIL drills (a minute or two).\n"
      "Writes reproduce.json and reproduce.html into the run directory, whose path is the last line.\n"
      "docs/reproduce.md explains every row.");
  cmd->add_option("--only", o.only, "Run one row by its id (e.g. 000-prop5, 003-energy, 000-yhex-search)");
  cmd->add_flag("--json", o.json, "Print reproduce.json on stdout (before the run directory)");
  cmd->add_flag("--search", o.search,
                "Add row 000-yhex-search: fly the Y-hex drill over a bounded grid of gains and sensor delays (12 flights)");
  cmd->add_flag("--fast", o.fast, "Only the analysis and equation rows (no flights)");
  cmd->add_option("--run-dir", o.run_dir, "Run directory (default runs/<time>-reproduce)");
}

int run_reproduce(const ReproduceOptions& o, const std::string& airframes_dir, const std::string& drills_dir) {
  std::vector<reproduce::RowDef> defs = reproduce::all_rows(o.search || o.only == "000-yhex-search");
  if (!o.only.empty()) {
    std::vector<reproduce::RowDef> one;
    for (auto& d : defs)
      if (d.id == o.only) one.push_back(d);
    if (one.empty()) {
      std::cerr << "hil reproduce: error: --only " << o.only << ": no such row; rows:";
      for (const auto& d : reproduce::all_rows(true)) std::cerr << " " << d.id;
      std::cerr << "\n";
      return 2;
    }
    defs = one;
  } else if (o.fast) {
    defs = reproduce::fast_rows();
  }
  reproduce::Context ctx;
  ctx.airframes_dir = airframes_dir;
  ctx.drills_dir = drills_dir;
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, "reproduce", ctx.run_dir); !e.empty()) {
    std::cerr << "hil reproduce: error: " << e << "\n";
    return 2;
  }
  ctx.quiet = true;
  std::vector<reproduce::Row> rows;
  int failed = 0;
  for (std::size_t i = 0; i < defs.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    std::cerr << "hil reproduce: [" << i + 1 << "/" << defs.size() << "] " << defs[i].id << ": " << defs[i].title << " ..." << std::flush;
    try {
      rows.push_back(defs[i].compute(ctx));
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cerr << " " << rows.back().verdict() << " (" << static_cast<int>(s * 10) / 10.0 << " s)\n";
    } catch (const std::exception& e) {
      std::cerr << " error: " << e.what() << "\n";
      ++failed;
    }
  }
  std::cerr << reproduce::rows_table(rows);
  const nlohmann::json j = reproduce::rows_json(rows);
  std::ofstream(ctx.run_dir + "/reproduce.json") << j.dump(2) << "\n";
  std::ofstream(ctx.run_dir + "/reproduce.html") << reproduce::render_reproduce_html(rows);
  std::cerr << "hil reproduce: " << j["agree"].get<int>() << " agree, " << j["differ"].get<int>() << " differ"
            << (failed ? ", " + std::to_string(failed) + " could not be computed" : "") << "; " << ctx.run_dir << "/reproduce.html\n";
  if (o.json) std::cout << j.dump(2) << "\n";
  std::cout << ctx.run_dir << "\n";
  return failed ? 3 : 0;
}

}  // namespace hil::cli
