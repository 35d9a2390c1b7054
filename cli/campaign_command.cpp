#include "campaign_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include <yaml-cpp/yaml.h>

#include "hil/analysis/sweep.hpp"
#include "hil/config/campaign_file.hpp"

#include "analyze_command.hpp"
#include "drill_command.hpp"
#include "hil/launch/campaign.hpp"
#include "hil/launch/in_process.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/postrun/campaign_table.hpp"
#include "hil/postrun/html.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;

int error(const std::string& msg) {
  std::cerr << "hil campaign: error: " << msg << "\n";
  return 2;
}

std::string rotors_text(const std::vector<int>& r) {
  std::string s;
  for (int i : r) s += (s.empty() ? "" : ",") + std::to_string(i + 1);
  return s;
}

// The table on stdout, campaign.csv and campaign.json; the exit status.
int report_campaign(const CampaignOptions& o, const config::CampaignFile& c, const std::string& dir,
                    const std::vector<launch::CampaignDrill>& drills, const std::vector<nlohmann::json>& reports, int parallel,
                    double wall_s, const nlohmann::json& split = nullptr) {
  const std::vector<postrun::CampaignRow> rows = postrun::campaign_rows(drills, reports);
  std::ofstream csv(dir + "/campaign.csv");
  csv << postrun::kCampaignCsvHeader;
  std::printf("%-12s %-8s %-5s %-9s %-10s %-14s %-7s %-21s %-7s %s\n", "airframe", "failed", "seed", "off", "verdict", "Def. 6",
              "agrees", "limit-aware", "agrees", "peak e_p");
  for (const postrun::CampaignRow& row : rows) {
    const launch::CampaignDrill& d = *row.drill;
    csv << row.csv;
    std::printf("%-12s %-8s %-5llu %-9s %-10s %-14s %-7s %-21s %-7s %.3f m\n", d.airframe.c_str(), rotors_text(d.failed).c_str(),
                static_cast<unsigned long long>(d.seed), rotors_text(row.off).c_str(), row.verdict.c_str(),
                d.predicted_hoverable ? "hoverable" : "not hoverable", row.agrees ? "yes" : "NO",
                core::to_string(d.limit_verdict), row.agrees_limit_aware ? "yes" : "NO", row.peak_position_error_m);
  }
  nlohmann::json out = postrun::campaign_json(c, rows);
  const double per_hour = wall_s > 0 ? 3600.0 * static_cast<double>(drills.size()) / wall_s : 0.0;
  const nlohmann::json speed = {{"drills", drills.size()},
                                {"parallel", parallel},
                                {"wall_s", wall_s},
                                {"sim_s", c.duration_s * static_cast<double>(drills.size())},
                                {"drills_per_hour", per_hour}};
  nlohmann::json speed_out = speed;
  if (!split.is_null()) speed_out["wall_split"] = split;
  if (wall_s > 0) out["speed"] = speed_out;  // a merge does not know how the drills were run
  std::ofstream(dir + "/campaign.json") << out.dump(2) << "\n";
  if (wall_s > 0 && !o.json_path.empty() && !(std::ofstream(o.json_path) << speed_out.dump(2) << "\n")) {
    std::cerr << "hil campaign: error: cannot write " << o.json_path << "\n";
  }
  std::printf("%s\n", out["comparison"]["text"].get<std::string>().c_str());
  const int disagreements = out["disagreements"].get<int>();
  std::printf("%zu drills, %d disagree with the limit-aware prediction, %d with Def. 6 alone%s\n", drills.size(), disagreements,
              out["def6_disagreements"].get<int>(),
              disagreements ? " (listed above with agrees = NO; see each run's report.html)" : "");
  if (wall_s > 0) std::printf("%.1f s of wall time, %d at a time: %.0f drills per hour\n", wall_s, parallel, per_hour);
  if (!split.is_null()) {
    std::printf("wall time: plan and analyses %.2f s, then per drill slot (wall x parallel / drills):\n",
                split["plan_and_analyses_s"].get<double>());
    std::printf("  start-up %.3f s (process, configuration, nodes), flight %.3f s, report %.3f s "
                "(summary, report.json, report.html); medians within a drill: nodes built %.3f s, flight %.3f s, report %.3f s\n",
                split["startup_s"].get<double>(), split["flight_s"].get<double>(), split["report_s"].get<double>(),
                split["median_startup_s"].get<double>(), split["median_flight_s"].get<double>(),
                split["median_report_s"].get<double>());
  }
  std::cout << dir << "\n";
  return disagreements == 0 ? 0 : 1;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// --in-process: where the campaign's wall time went, per drill slot (wall_s x parallel /
// drills): flight and report as the drills measured them (summary.json "wall_split"), and
// start-up the rest (the drill process' start and exit, loading its files, building the
// nodes).
nlohmann::json wall_split(const std::vector<launch::CampaignDrill>& drills, int parallel, double wall_s) {
  std::vector<double> startup, flight, report;
  for (const launch::CampaignDrill& d : drills) {
    const nlohmann::json s = postrun::read_json_file(d.run_dir + "/summary.json");
    if (!s.contains("wall_split")) continue;
    startup.push_back(s["wall_split"].value("startup_s", 0.0));
    flight.push_back(s["wall_split"].value("flight_s", 0.0));
    report.push_back(s["wall_split"].value("report_s", 0.0));
  }
  const double n = static_cast<double>(std::max<std::size_t>(drills.size(), 1));
  const double slot = wall_s * parallel / n;
  double f = 0, r = 0;
  for (std::size_t i = 0; i < flight.size(); ++i) {
    f += flight[i];
    r += report[i];
  }
  f /= n;
  r /= n;
  return {{"per_drill_slot_s", slot},    {"startup_s", std::max(0.0, slot - f - r)}, {"flight_s", f}, {"report_s", r},
          {"median_startup_s", median(startup)}, {"median_flight_s", median(flight)},      {"median_report_s", median(report)}};
}

// One airframe of an atlas: the base with the swept parameter at `value`.
struct SweepMember {
  std::string name;
  double value = 0.0;
};

// --family/--sweep: writes each member of the sweep as an airframe file DIR/airframes/NAME.yaml
// (the base file with the parameter set and its own name) and makes them the campaign's
// airframes; a member that cannot hover statically is left out, saying so. An error, or "".
std::string sweep_airframes(const CampaignOptions& o, const std::string& airframes_dir, const std::string& dir,
                            config::CampaignFile& c, std::vector<SweepMember>& members) {
  const std::string base = o.base.empty() ? analysis::sweep_base(o.family) : o.base;
  if (base.empty()) return "--family '" + o.family + "': expected hexarotor, tilted_multirotor or dual_tilt_hexarotor";
  const std::string base_path = config::resolve_airframe(base, airframes_dir);
  config::AirframeFile file = config::load_airframe_file(base_path);
  if (!file.generator || o.family != config::family_name(file.generator->geometry))
    return "--base " + file.source + " is not a " + o.family + " generator airframe";
  const analysis::SweepRange s = analysis::parse_sweep(o.sweep);
  const YAML::Node base_yaml = YAML::LoadFile(base_path);
  fs::create_directories(dir + "/airframes");
  c.airframes.clear();
  for (int i = 0; i < s.count(); ++i) {
    const double v = s.value(i);
    config::set_generator_parameter(file, s.name, v);  // validated as the loader would
    char name[96];
    std::snprintf(name, sizeof name, "%s-%s%g", file.airframe.name.c_str(), s.name.c_str(), v);
    if (const std::string why = launch::cannot_hover(file, name); !why.empty()) {
      std::cerr << "hil campaign: atlas: " << name << " left out: " << why << "\n";
      continue;
    }
    YAML::Node y = YAML::Clone(base_yaml);
    y["name"] = std::string(name);
    y["description"] = "member of the " + o.family + " sweep " + o.sweep + " of " + file.airframe.name;
    y["generator"][config::generator_parameter_key(s.name)] = v;
    const std::string path = dir + "/airframes/" + name + ".yaml";
    std::ofstream(path) << "# hil campaign --family " << o.family << " --sweep " << o.sweep << "\n" << y << "\n";
    c.airframes.push_back(path);
    members.push_back({name, v});
  }
  if (members.empty()) return "--sweep " + o.sweep + ": no member of the sweep can hover statically";
  std::cerr << "hil campaign: atlas of " << members.size() << " " << o.family << " airframes, " << o.sweep << ", from "
            << file.source << "\n";
  return "";
}

// DIR/campaign.html: the campaign's figures and, for an atlas, the recovered fraction of the
// drills of each member against the swept parameter beside the fractions the analysis
// predicts (limit-aware, and Def. 6 alone), offline like the drill report.
void write_campaign_html(const config::CampaignFile& c, const std::string& dir, const std::vector<launch::CampaignDrill>& drills,
                         const std::vector<nlohmann::json>& reports, const std::vector<SweepMember>& members,
                         const CampaignOptions& o, double wall_s, int parallel) {
  const std::vector<postrun::CampaignRow> rows = postrun::campaign_rows(drills, reports);
  postrun::HtmlReport h;
  h.title = "Campaign " + c.name + (members.empty() ? "" : ": robustness atlas, " + o.family + " " + o.sweep);
  int recovered = 0, disagree = 0;
  for (const postrun::CampaignRow& r : rows) {
    recovered += r.verdict == "recovered" ? 1 : 0;
    disagree += r.agrees_limit_aware ? 0 : 1;
  }
  h.verdict = disagree == 0 ? "agrees with the analysis" : std::to_string(disagree) + " disagree with the analysis";
  h.summary = {{"drills", std::to_string(drills.size())},
               {"recovered", std::to_string(recovered)},
               {"disagree with the limit-aware prediction", std::to_string(disagree)},
               {"wall time", postrun::fmt("%.1f s", wall_s) + ", " + std::to_string(parallel) + " at a time" +
                                 (o.in_process ? ", in process" : "")},
               {"drills per hour", postrun::fmt("%.0f", wall_s > 0 ? 3600.0 * static_cast<double>(drills.size()) / wall_s : 0.0)},
               {"losses, seeds", std::string(c.single ? "single" : "") + (c.pairs ? " pairs" : "") + ", " +
                                     std::to_string(c.seeds.size()) + " seed(s), " + postrun::fmt("%g s", c.duration_s) +
                                     " each"}};
  if (!members.empty()) {
    postrun::Plot p;
    const std::string swept = o.sweep.substr(0, o.sweep.find('='));
    p.title = "Recovered fraction against " + swept + " (" + std::to_string(drills.size()) + " drills)";
    p.y_label = "fraction of drills";
    const std::string key = config::generator_parameter_key(swept);  // its unit is in its name
    p.x_label = swept + (key.ends_with("_deg") ? " [deg]" : key.ends_with("_m") ? " [m]" : "");
    postrun::Series flown{"recovered (closed loop)", {}, {}};
    postrun::Series limit{"predicted: limit-aware", {}, {}};
    postrun::Series def6{"predicted: Def. 6", {}, {}};
    for (const SweepMember& m : members) {
      int n = 0, rec = 0, lim = 0, d6 = 0;
      for (const postrun::CampaignRow& r : rows) {
        if (r.drill->airframe != m.name) continue;
        ++n;
        rec += r.verdict == "recovered" ? 1 : 0;
        lim += r.drill->limit_verdict == core::LimitVerdict::kRecoverable ? 1 : 0;
        d6 += r.drill->predicted_hoverable ? 1 : 0;
      }
      if (n == 0) continue;
      for (const auto& [s, k] : {std::pair{&flown, rec}, std::pair{&limit, lim}, std::pair{&def6, d6}}) {
        s->t_s.push_back(m.value);
        s->y.push_back(static_cast<double>(k) / n);
      }
      h.events.push_back(postrun::fmt("%8g", m.value) + "  " + m.name + ": " + std::to_string(rec) + " of " + std::to_string(n) +
                         " recovered, " + std::to_string(lim) + " predicted (limit-aware), " + std::to_string(d6) + " (Def. 6)");
    }
    p.series = {flown, limit, def6};
    h.plots.push_back(p);
  }
  for (const postrun::CampaignRow& r : rows) {
    if (!r.agrees_limit_aware)
      h.events.push_back("disagrees: " + r.drill->name + " " + r.verdict + ", predicted " + core::to_string(r.drill->limit_verdict));
  }
  std::ofstream(dir + "/campaign.html") << postrun::render_html(h);
}

// Shell words: 'text' with every ' closed, escaped and reopened.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// --list: the plan (DIR/drills/*.yaml, DIR/campaign.yaml) and one self-contained command a
// drill on stdout, for a job runner (GNU parallel, a Slurm array, a CI matrix); then
// `hil campaign merge DIR` builds the table.
int list_campaign(const std::string& file, const std::string& dir, const std::vector<launch::CampaignDrill>& drills,
                  const std::string& data_root, const SecureRun& secure, bool in_process) {
  std::error_code ec;
  fs::copy_file(file, dir + "/campaign.yaml", fs::copy_options::overwrite_existing, ec);
  if (ec) return error("cannot copy " + file + " to " + dir + "/campaign.yaml: " + ec.message());
  const std::string self = fs::canonical("/proc/self/exe").string();
  for (const launch::CampaignDrill& d : drills) {
    std::cout << "HIL_HOME=" << quoted(data_root) << " " << quoted(self) << " drill " << quoted(d.drill_path) << " --run-dir "
              << quoted(d.run_dir) << " --quiet";
    for (const std::string& a : secure.drill_args()) std::cout << " " << quoted(a);
    std::cout << (in_process ? " --in-process\n" : "\n");
  }
  std::cerr << "hil campaign: " << drills.size() << " drill commands; when they have run: hil campaign merge " << dir << "\n";
  return 0;
}

// plan_campaign's refusal, or what it threw (a drill file it could not write).
std::string plan(const config::CampaignFile& c, const std::string& dir, std::vector<launch::CampaignDrill>& drills) {
  try {
    return launch::plan_campaign(c, dir, drills);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
}

// `merge DIR [DIR...]`: the plan of the first DIR (its campaign.yaml, as --list left it), each
// drill's report.json from whichever DIR holds DIR/<drill>/report.json.
int merge_campaign(const CampaignOptions& o, const std::string& airframes_dir) {
  const std::string dir = o.merge_dirs.front();
  config::CampaignFile c;
  try {
    c = config::load_campaign_file(dir + "/campaign.yaml", airframes_dir);
  } catch (const config::ConfigError& e) {
    return error(std::string(e.what()) + " (merge takes the directory `hil campaign FILE --list --run-dir DIR` made)");
  }
  std::vector<launch::CampaignDrill> drills;
  if (const std::string e = plan(c, dir, drills); !e.empty()) return error(e);
  std::vector<nlohmann::json> reports(drills.size());
  std::vector<std::string> missing;
  for (std::size_t i = 0; i < drills.size(); ++i) {
    for (const std::string& d : o.merge_dirs) {
      const fs::path report = fs::path(d) / drills[i].name / "report.json";
      if (!fs::exists(report)) continue;
      reports[i] = postrun::read_json_file(report.string());
      drills[i].run_dir = report.parent_path().string();
      break;
    }
    if (reports[i].empty()) missing.push_back(drills[i].name);
  }
  if (!missing.empty()) {
    std::string names;
    for (std::size_t k = 0; k < missing.size() && k < 5; ++k) names += (k ? ", " : "") + missing[k];
    return error(std::to_string(missing.size()) + " of " + std::to_string(drills.size()) +
                 " drills have no readable <drill>/report.json in the directories given: " + names +
                 (missing.size() > 5 ? ", ..." : ""));
  }
  std::cerr << "hil campaign: " << c.name << ": merged " << drills.size() << " drills from " << o.merge_dirs.size()
            << " director" << (o.merge_dirs.size() == 1 ? "y" : "ies") << "\n";
  return report_campaign(o, c, dir, drills, reports, 0, 0.0);
}

}  // namespace

void add_campaign_command(CLI::App& app, CampaignOptions& o) {
  CLI::App* cmd =
      app.add_subcommand("campaign",
                         "Run a matrix of fault drills (airframes x failed rotors, single and pairs, x seeds) in parallel\n"
                         "and compare each verdict with the analysis' two predictions for the rotors left: seed 000 Def. 6,\n"
                         "and the limit-aware one (hover within the speed limits, authority for the transient). Writes "
                         "campaign.json and campaign.csv; prints the run directory last.");
  cmd->add_option("file", o.file, "Campaign YAML (docs/drills.md), e.g. campaigns/hexarotors-single.yaml");
  cmd->add_flag("--list", o.list,
                "Run nothing: plan the drills into the run directory and print one self-contained `hil drill` command\n"
                "per drill (for GNU parallel, a Slurm job array or a CI matrix); then `hil campaign merge DIR`");
  CLI::App* merge = cmd->add_subcommand(
      "merge", "The campaign table (campaign.csv, campaign.json) from drills run by `--list`'s commands: the plan of the\n"
               "first DIR, each drill's report from whichever DIR holds DIR/<drill>/report.json");
  merge->add_option("dirs", o.merge_dirs, "Run directories (the first is the one --list made)")->required();
  cmd->add_option("--run-dir", o.run_dir, "Campaign directory (default runs/<time>-campaign-<name>)");
  cmd->add_option("--parallel", o.parallel, "Drills at once (default: the file's)")->check(CLI::Range(1, 64));
  add_secure_options(cmd, o.secure);
  add_controller_options(cmd, o.controller);
  cmd->add_flag("--in-process", o.in_process,
                "Every drill in the in-process lane (hil drill --in-process: lockstep SIL, the nodes in one process,\n"
                "no DDS); the output splits the wall time into start-up, flight and report");
  cmd->add_option("--family", o.family,
                  "A robustness atlas: the drills' airframes are the members of a generator sweep of this family\n"
                  "(hexarotor, tilted_multirotor, dual_tilt_hexarotor) in place of the file's; with --sweep");
  cmd->add_option("--sweep", o.sweep,
                  "The atlas' swept parameter, NAME=START:STOP:STEP (angles in degrees, e.g. beta=-60:60:5), as\n"
                  "hil analyze --sweep; campaign.html plots the recovered fraction against it beside the prediction");
  cmd->add_option("--base", o.base,
                  "The atlas' base airframe, whose other parameters stay (default: tilt-hex, tilted-quad, fast-hex)");
  cmd->add_option("--json", o.json_path, "Also write the speed figures (wall_s, drills_per_hour, ...) as one JSON object here");
  cmd->add_option("--keep-logs", o.keep_logs,
                  "disagreeing (default): keep the run log (run.hlog) of each drill that disagrees with a prediction or was\n"
                  "lost, only the reports of the others; all: keep every log")
      ->check(CLI::IsMember({"disagreeing", "all"}));
}

// --keep-logs disagreeing: a drill that agrees with both predictions keeps its reports, not
// its run log (most of a campaign's bytes); a lost drill (no report) or a disagreeing one
// keeps everything. True if the log was removed.
bool drop_log_if_agreeing(const CampaignOptions& o, const launch::CampaignDrill& d, const nlohmann::json& report) {
  if (o.keep_logs == "all" || report.empty()) return false;
  const postrun::CampaignRow row = postrun::campaign_rows({d}, {report}).front();
  if (!row.agrees || !row.agrees_limit_aware) return false;
  std::error_code ec;
  return fs::remove(d.run_dir + "/run.hlog", ec);
}

namespace {
// What is wrong with the options for this campaign (its controller applied), or "".
std::string options_refusal(const CampaignOptions& o, config::CampaignFile& c) {
  if (const std::string why = apply_controller_option(o.controller, c.controller); !why.empty()) return why;
  if (o.family.empty() != o.sweep.empty()) return "an atlas needs both --family and --sweep";
  if (!o.sweep.empty() && o.list) return "--sweep: not with --list (the drills' airframes are made in the run directory)";
  config::RunConfig probe;  // the campaign's nodes, to check their security files once
  probe.wiring = c.wiring;
  if (const std::string why = apply_secure_run(o.secure, probe); !why.empty()) return why;
  probe.controller_command = c.controller.command;
  if (const std::string why = o.in_process ? launch::in_process_refusal(probe) : ""; !why.empty()) return c.name + ": " + why;
  return "";
}
}  // namespace

int run_campaign(const CampaignOptions& o, const std::string& airframes_dir, const std::string& data_root) {
  if (!o.merge_dirs.empty()) return merge_campaign(o, airframes_dir);
  if (o.file.empty()) return error("a campaign file is needed, e.g. hil campaign campaigns/hexarotors-single.yaml");
  config::CampaignFile c;
  try {
    c = config::load_campaign_file(o.file, airframes_dir);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  }
  if (const std::string why = options_refusal(o, c); !why.empty()) return error(why);
  const auto plan_t0 = std::chrono::steady_clock::now();
  std::string dir;
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, "campaign-" + c.name, dir); !e.empty()) return error(e);
  std::vector<SweepMember> members;
  if (!o.sweep.empty()) {
    try {
      if (const std::string e = sweep_airframes(o, airframes_dir, dir, c, members); !e.empty()) return error(e);
    } catch (const config::ConfigError& e) {
      return error(e.what());
    }
  }
  std::vector<launch::CampaignDrill> drills;
  if (const std::string e = plan(c, dir, drills); !e.empty()) return error(e);
  if (o.list) return list_campaign(o.file, dir, drills, data_root, o.secure, o.in_process);

  const int parallel = o.parallel > 0 ? o.parallel : c.parallel;
  // The plan's analyses count in the campaign's wall time (in process they are a part worth saying).
  const double plan_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - plan_t0).count();
  std::cerr << "hil campaign: " << c.name << ": " << drills.size() << " drills, " << parallel << " at a time, "
            << config::to_string(c.wiring) << ", " << c.duration_s << " s each\n";
  std::vector<nlohmann::json> reports(drills.size());
  std::size_t done = 0;
  std::size_t logs_dropped = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto on_done = [&](std::size_t i, const launch::Child& child) {
    const launch::CampaignDrill& d = drills[i];
    reports[i] = postrun::read_json_file(d.run_dir + "/report.json");
    logs_dropped += drop_log_if_agreeing(o, d, reports[i]) ? 1 : 0;
    ++done;
    const std::string verdict = !reports[i].empty() ? reports[i].value("verdict", "?") : "no report (" + child.describe() + ")";
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "  [%zu/%zu] %-26s %-10s predicted %-13s limit-aware %-20s %6.0f s\n", done, drills.size(),
                 d.name.c_str(), verdict.c_str(), d.predicted_hoverable ? "hoverable" : "not hoverable",
                 core::to_string(d.limit_verdict), wall);
  };
  // In process: each drill `hil drill FILE --in-process` in a child forked from here, which
  // starts with the analyses computed once here for all.
  const auto in_process_drill = [&](std::size_t i) {
    DrillOptions d;
    d.drill = drills[i].drill_path;
    d.run_dir = drills[i].run_dir;
    d.quiet = true;
    d.in_process = true;
    return run_drill(d, airframes_dir, data_root + "/drills");
  };
  if (o.in_process) launch::warm_analyses(c.airframes, c.stop_opposite);
  const double warm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string failed = o.in_process ? launch::fork_campaign_drills(drills, parallel, dir, in_process_drill, on_done)
                                          : launch::run_campaign_drills(drills, parallel, dir, o.secure.drill_args(), on_done);
  if (!failed.empty()) return error(failed);
  std::fprintf(stderr, "hil campaign: run logs kept: %zu of %zu drills (%s)\n", drills.size() - logs_dropped, drills.size(),
               o.keep_logs == "all" ? "--keep-logs all" : "those that disagree with a prediction or were lost; --keep-logs all keeps every one");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json split = nullptr;
  if (o.in_process) {
    split = wall_split(drills, parallel, wall_s - warm_s);
    split["plan_and_analyses_s"] = plan_s + warm_s;
  }
  const int status = report_campaign(o, c, dir, drills, reports, parallel, wall_s + plan_s, split);
  write_campaign_html(c, dir, drills, reports, members, o, wall_s + plan_s, parallel);
  return status;
}

}  // namespace hil::cli
