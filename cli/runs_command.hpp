// `hil runs`: the run directories under runs/ (time, kind, airframe, verdict, size), and
// `hil runs prune --keep N | --older-than DAYS` removing the others (README "hil runs").
#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>

namespace hil::cli {

struct RunsOptions {
  std::string root = "runs";
  bool prune = false;
  std::optional<std::size_t> keep;       // --keep N: the N newest stay
  std::optional<double> older_than_days;  // --older-than DAYS: younger ones stay
  bool yes = false;                       // --yes: remove without asking
  bool dry_run = false;                   // --dry-run: list what would go
};

void add_runs_command(CLI::App& app, RunsOptions& o);
// `in`: where the answer to "remove?" is read (standard input); `interactive`: it is a terminal.
int run_runs(const RunsOptions& o, std::istream& in, bool interactive, std::ostream& out, std::ostream& err);

}  // namespace hil::cli
