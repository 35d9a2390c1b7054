#include "runs_command.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <stdexcept>

#include "hil/postrun/run_dirs.hpp"

namespace hil::cli {

namespace {

std::string local_time(std::int64_t t_s) {
  const auto t = static_cast<std::time_t>(t_s);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M", std::localtime(&t));
  return buf;
}

std::string megabytes(std::uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

void print_row(std::ostream& out, const postrun::RunDir& r) {
  char line[512];
  std::snprintf(line, sizeof line, "%-16s  %-8s  %-12s  %-14s  %10s  %s%s\n", local_time(r.time_s).c_str(), r.kind.c_str(),
                r.airframe.empty() ? "-" : r.airframe.c_str(), r.verdict.empty() ? "-" : r.verdict.c_str(),
                megabytes(r.bytes).c_str(), r.name.c_str(), r.running ? "  (running)" : "");
  out << line;
}

void print_header(std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "%-16s  %-8s  %-12s  %-14s  %10s  %s\n", "time", "kind", "airframe", "verdict", "size", "run");
  out << line;
}

int list_runs(const RunsOptions& o, const postrun::RunScan& scan, std::ostream& out) {
  std::uint64_t total = 0;
  print_header(out);
  for (const postrun::RunDir& r : scan.runs) {
    print_row(out, r);
    total += r.bytes;
  }
  out << scan.runs.size() << " runs, " << megabytes(total) << " in " << o.root << "/";
  if (!scan.not_runs.empty()) out << " (" << scan.not_runs.size() << " other entries there are not runs: never pruned)";
  out << "\n";
  return 0;
}

bool confirmed(const RunsOptions& o, std::istream& in, bool interactive, std::ostream& out, std::ostream& err) {
  if (o.yes) return true;
  if (!interactive) {
    err << "hil runs prune: not removing without --yes (standard input is not a terminal to ask on)\n";
    return false;
  }
  out << "remove them? [y/N] " << std::flush;
  std::string answer;
  std::getline(in, answer);
  return answer == "y" || answer == "Y" || answer == "yes";
}

int prune_runs(const RunsOptions& o, const postrun::RunScan& scan, std::istream& in, bool interactive, std::ostream& out,
               std::ostream& err) {
  if (!o.keep && !o.older_than_days) {
    err << "hil runs prune: say what to keep: --keep N (the N newest runs) and/or --older-than DAYS\n";
    return 2;
  }
  const std::int64_t now = std::chrono::duration_cast<std::chrono::seconds>(
                               std::chrono::system_clock::now().time_since_epoch()).count();
  const auto doomed = postrun::select_prune(scan, {o.keep, o.older_than_days}, now);
  std::uint64_t bytes = 0;
  if (!doomed.empty()) print_header(out);
  for (const postrun::RunDir* r : doomed) {
    print_row(out, *r);
    bytes += r->bytes;
  }
  out << doomed.size() << " of " << scan.runs.size() << " runs to remove (" << megabytes(bytes) << ")";
  std::size_t running = 0;
  for (const postrun::RunDir& r : scan.runs) running += r.running ? 1 : 0;
  if (running > 0) out << "; " << running << " running, kept";
  out << "\n";
  if (doomed.empty() || o.dry_run) return 0;
  if (!confirmed(o, in, interactive, out, err)) return interactive ? 0 : 2;  // "no", or nobody to ask
  int failures = 0;
  for (const postrun::RunDir* r : doomed) {
    if (const std::string why = postrun::remove_run(*r); !why.empty()) {
      err << "hil runs prune: " << why << "\n";
      ++failures;
    }
  }
  out << "removed " << doomed.size() - static_cast<std::size_t>(failures) << " runs\n";
  return failures == 0 ? 0 : 1;
}

}  // namespace

void add_runs_command(CLI::App& app, RunsOptions& o) {
  CLI::App* cmd = app.add_subcommand("runs", "List the run directories (time, kind, airframe, verdict, size), newest first");
  cmd->add_option("--root", o.root, "Where the runs are (default runs)");
  CLI::App* prune = cmd->add_subcommand(
      "prune", "Remove old runs: all but the --keep N newest and/or those older than --older-than DAYS.\n"
               "Only run directories (config.yaml of hil fly/drill, campaign.yaml) are ever removed, never a running one.");
  prune->add_option("--keep", o.keep, "Keep the N newest runs")->check(CLI::NonNegativeNumber);
  prune->add_option("--older-than", o.older_than_days, "Remove only runs older than DAYS")->check(CLI::NonNegativeNumber);
  prune->add_flag("--yes,-y", o.yes, "Do not ask");
  prune->add_flag("--dry-run", o.dry_run, "Only list what would be removed");
  prune->add_option("--root", o.root, "Where the runs are (default runs)");
  prune->callback([&o] { o.prune = true; });
}

int run_runs(const RunsOptions& o, std::istream& in, bool interactive, std::ostream& out, std::ostream& err) {
  postrun::RunScan scan;
  try {
    scan = postrun::scan_runs(o.root);
  } catch (const std::runtime_error& e) {
    err << "hil runs: error: " << e.what() << "\n";
    return 2;
  }
  return o.prune ? prune_runs(o, scan, in, interactive, out, err) : list_runs(o, scan, out);
}

}  // namespace hil::cli
