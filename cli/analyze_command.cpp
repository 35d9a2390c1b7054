#include "analyze_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "hil/analysis/analysis_json.hpp"
#include "hil/analysis/sweep.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"

namespace hil::cli {

namespace {

using core::AirframeAnalysis;
using core::LossCase;
using core::StaticHover;
using nlohmann::json;
using analysis::kHoverHeightM;

template <typename T>
std::string strf(const char* format, T value) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

std::string rotor_list(const std::vector<int>& zero_based) {
  if (zero_based.empty()) return "none";
  std::string s;
  for (int k : zero_based) s += (s.empty() ? "" : ",") + std::to_string(k + 1);
  return s;
}

std::string vec3(const Eigen::Vector3d& v) {
  return "[" + strf("%.4f", v.x()) + ", " + strf("%.4f", v.y()) + ", " + strf("%.4f", v.z()) + "]";
}

const char* yes(bool b) { return b ? "yes" : "no"; }

std::string margin_text(double m) { return std::isfinite(m) ? strf("%.4g", m) : std::string("none (no u in ker F2 with sum 1)"); }

void print_matrix(std::ostream& out, const char* title, const Eigen::MatrixXd& M, const std::vector<int>& active) {
  out << title << "\n       ";
  for (int k : active) out << strf("%12s", ("rotor " + std::to_string(k + 1)).c_str());
  out << "\n";
  const char* axis[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    out << "    " << axis[i] << "  ";
    for (Eigen::Index j = 0; j < M.cols(); ++j) out << strf("%12.4e", M(i, j));
    out << "\n";
  }
}

std::string verdict_text(const core::StaticHover& h, const core::HoverAuthority& a, const core::Airframe& af) {
  return core::to_string(core::limit_verdict(h, a, af.mass_kg, af.gravity_mps2, kHoverHeightM));
}

void print_loss_table(std::ostream& out, const std::vector<LossCase>& cases, const core::Airframe& af) {
  out << "    lost     hoverable  margin      rank F2  coupling  alpha margin  limit-aware           d*\n";
  for (const auto& lc : cases) {
    out << "    " << strf("%-8s", rotor_list(lc.lost).c_str()) << " " << strf("%-10s", yes(lc.hover.statically_hoverable)) << " "
        << strf("%-11s", std::isfinite(lc.hover.hover_margin) ? strf("%.4g", lc.hover.hover_margin).c_str() : "none") << " "
        << lc.actuation.rank_F2 << "        " << strf("%-9s", core::to_string(lc.actuation.coupling)) << " "
        << strf("%-13s", lc.authority.defined && std::isfinite(lc.authority.angular_acceleration_margin_radps2)
                             ? strf("%.3g", lc.authority.angular_acceleration_margin_radps2).c_str()
                             : "-")
        << " " << strf("%-21s", verdict_text(lc.hover, lc.authority, af).c_str())
        << (lc.hover.d_star_B.isZero() ? "-" : vec3(lc.hover.d_star_B)) << "\n";
  }
}

void print_coupling(std::ostream& out, const core::ActuationClass& a) {
  out << "\nForce/moment coupling (seed 000 Sec. III)\n";
  out << "  rank F1 = " << a.rank_F1 << ", rank F2 = " << a.rank_F2 << ", rank F = " << a.rank_F << "\n";
  out << "  free force space F_B: dim " << a.free_force_dim << " (dim F = " << a.force_dim << ")\n";
  const char* coupling_name = a.coupling == core::Coupling::kFullyCoupled       ? "fully coupled"
                              : a.coupling == core::Coupling::kPartiallyCoupled ? "partially coupled"
                                                                                : "un-coupled";
  std::string dclass = a.D3    ? "D3 fully actuated"
                       : a.SD2 ? "D2, SD2 single decoupled plane"
                       : a.SD1 ? "D1, SD1 single decoupled direction"
                               : "no decoupled direction";
  out << "  class: " << core::to_string(a.coupling) << " (" << coupling_name << "), " << dclass << "\n";
}

void print_static_hover(std::ostream& out, const AirframeAnalysis& r) {
  const auto& h = r.hover;
  out << "\nStatic hover (Def. 6)\n";
  out << "  (11) rank F2 = 3                      " << yes(h.rank_F2_full) << "\n";
  out << "  (26) some u > 0 in ker F2             " << yes(h.positive_kernel) << "   hover margin " << margin_text(h.hover_margin)
      << "\n";
  out << "  (28) some u >= 0 in ker F2, F1 u != 0 " << yes(h.force_in_kernel) << "\n";
  out << "  statically hoverable: " << (h.statically_hoverable ? "YES" : "NO") << "\n";
  if (!h.d_star_B.isZero()) {
    out << "  preferential direction d* (Prop. 4, body frame) = " << vec3(h.d_star_B) << "\n";
    out << "    d* = F1 u / |F1 u| at the leximin kernel input u (sum 1):";
    for (Eigen::Index j = 0; j < h.u_bar.size(); ++j) out << strf(" %.4f", h.u_bar[j]);
    out << "\n";
  }
  if (r.hover_input.defined) {
    out << "  hover input for the weight along d*:\n    rotor   speed [rad/s]   % of max\n";
    for (size_t j = 0; j < r.active.size(); ++j) {
      out << "    " << strf("%-7d", r.active[j] + 1) << strf("%13.1f", r.hover_input.speed_radps[static_cast<Eigen::Index>(j)])
          << strf("%11.1f", r.hover_input.percent_of_max[static_cast<Eigen::Index>(j)]) << "\n";
    }
    out << "    within the rotor speed limits: " << yes(r.hover_input.within_limits) << "\n";
  }
}

void print_authority(std::ostream& out, const core::StaticHover& h, const core::HoverAuthority& au, const core::Airframe& af) {
  out << "\nAuthority within the rotor speed limits (docs/analyze-json.md)\n";
  out << "  zero moment, thrust along d* = weight, inside the limits: " << yes(au.within_limits) << "\n";
  if (au.thrust_min_N <= au.thrust_max_N) {
    out << "  thrust along d* with zero moment: " << strf("%.2f", au.thrust_min_N) << " to " << strf("%.2f", au.thrust_max_N)
        << " N (weight " << strf("%.2f", af.weight_N()) << " N)\n";
  } else {
    out << "  thrust along d* with zero moment: none within the limits\n";
  }
  out << "  angular acceleration margin (any direction): "
      << (std::isfinite(au.angular_acceleration_margin_radps2) ? strf("%.4g", au.angular_acceleration_margin_radps2) + " rad/s^2"
                                                               : std::string("none"));
  if (!au.weakest_direction_B.isZero()) out << ", weakest along " << vec3(au.weakest_direction_B);
  out << "\n  tilt from level to the hover attitude " << strf("%.1f", au.tilt_rad * 180.0 / std::numbers::pi)
      << " deg, angular acceleration about its axis " << strf("%.4g", au.tilt_axis_acceleration_radps2) << " rad/s^2\n";
  out << "  limit-aware prediction (hover at " << kHoverHeightM << " m): " << verdict_text(h, au, af) << "\n";
}

void print_losses(std::ostream& out, const AirframeAnalysis& r, const core::Airframe& af, bool pairs) {
  out << "\nOne more rotor lost (Defs. 7-9)\n";
  print_loss_table(out, r.single_losses, af);
  int robust = 0;
  for (const auto& lc : r.single_losses) robust += lc.hover.statically_hoverable ? 1 : 0;
  out << "  robustness: " << core::to_string(r.robustness) << " (" << robust << " of " << r.single_losses.size()
      << " single losses keep static hover)\n";
  if (!pairs) return;
  out << "\nTwo more rotors lost\n";
  print_loss_table(out, r.pair_losses, af);
  int ok = 0;
  int ok_limits = 0;
  for (const auto& lc : r.pair_losses) {
    ok += lc.hover.statically_hoverable ? 1 : 0;
    ok_limits += core::limit_verdict(lc.hover, lc.authority, af.mass_kg, af.gravity_mps2, kHoverHeightM) ==
                 core::LimitVerdict::kRecoverable;
  }
  out << "  " << ok << " of " << r.pair_losses.size() << " double losses keep static hover (Def. 6), " << ok_limits
      << " within the rotor limits with authority for the transient\n";
}

void print_analysis(std::ostream& out, const config::AirframeFile& file, const AirframeAnalysis& r, bool pairs) {
  const core::Airframe& af = file.airframe;
  out << "Airframe " << af.name << " (" << file.source << ")\n";
  if (!af.description.empty()) out << "  " << af.description << "\n";
  out << "  " << af.n_rotors() << " rotors, mass " << af.mass_kg << " kg, weight " << strf("%.3f", af.weight_N())
      << " N, failed rotors: " << rotor_list(r.failed) << "\n\n";
  print_matrix(out, "F1, force input matrix (eq. 8) [N per (rad/s)^2]:", r.allocation.F1, r.active);
  print_matrix(out, "F2, moment input matrix (eq. 8) [N m per (rad/s)^2]:", r.allocation.F2, r.active);
  print_coupling(out, r.actuation);
  print_static_hover(out, r);
  if (r.authority.defined) print_authority(out, r.hover, r.authority, af);
  print_losses(out, r, af, pairs);
}

int error(const std::string& msg) {
  std::cerr << "hil analyze: error: " << msg << "\n";
  return 2;
}

int run_single(const AnalyzeOptions& o, const std::string& airframes_dir) {
  const config::AirframeFile file = config::load_airframe_file(config::resolve_airframe(o.airframe, airframes_dir));
  const int n = file.airframe.n_rotors();
  std::vector<int> failed;
  for (int k : o.lose) {
    if (k < 1 || k > n) {
      return error("--lose " + std::to_string(k) + ": " + file.airframe.name + " has rotors 1 to " + std::to_string(n));
    }
    failed.push_back(k - 1);
  }
  const AirframeAnalysis r = core::analyze_airframe(file.airframe, failed, o.pairs);
  if (o.json) {
    std::cout << analysis::analysis_json(file, r, o.pairs).dump(2) << "\n";
  } else {
    print_analysis(std::cout, file, r, o.pairs);
  }
  return 0;
}

}  // namespace

namespace {

int run_sweep(const AnalyzeOptions& o, const std::string& airframes_dir) {
  // The sweep starts from a shipped member of the family: its mass and propulsion stay.
  const std::string base = o.base.empty() ? analysis::sweep_base(o.family) : o.base;
  if (base.empty()) return error("--family '" + o.family + "': expected hexarotor, tilted_multirotor or dual_tilt_hexarotor");
  config::AirframeFile file = config::load_airframe_file(config::resolve_airframe(base, airframes_dir));
  if (!file.generator || o.family != config::family_name(file.generator->geometry)) {
    return error("--base " + file.source + " is not a " + o.family + " generator airframe");
  }
  for (const std::string& kv : o.set) {
    const auto eq = kv.find('=');
    double v = 0;
    try {
      if (eq == std::string::npos) throw std::invalid_argument(kv);
      size_t used = 0;
      v = std::stod(kv.substr(eq + 1), &used);
      if (used != kv.size() - eq - 1) throw std::invalid_argument(kv);
    } catch (const std::exception&) {
      return error("'" + kv + "': expected NAME=VALUE with a number");
    }
    config::set_generator_parameter(file, kv.substr(0, eq), v);
  }
  const analysis::SweepRange s = analysis::parse_sweep(o.sweep);
  const std::string csv_path = o.csv.empty() ? "sweep-" + o.family + "-" + s.name + ".csv" : o.csv;
  std::ofstream csv(csv_path);
  if (!csv) return error("cannot write " + csv_path);

  const int n = file.airframe.n_rotors();
  csv << s.name << ",rank_F1,rank_F2,rank_F,coupling,free_force_dim,statically_hoverable,hover_margin,"
      << "robust_single_losses,robustness\n";
  std::cout << "Sweep of " << s.name << " for the " << o.family << " family (other parameters from " << file.source << ")\n";
  std::cout << strf("%10s", s.name.c_str())
            << "  rank F1  rank F2  rank F  class  dim F_B  hoverable  margin     robust  robustness\n";
  for (const analysis::SweepPoint& p : analysis::sweep_generator(file, s)) {
    const double v = p.value;
    const AirframeAnalysis& r = p.analysis;
    const int robust = p.robust_single_losses;
    const std::string margin = std::isfinite(r.hover.hover_margin) ? strf("%.4g", r.hover.hover_margin) : "none";
    std::cout << strf("%10g", v) << strf("%9d", r.actuation.rank_F1) << strf("%9d", r.actuation.rank_F2)
              << strf("%8d", r.actuation.rank_F) << "  " << strf("%-5s", core::to_string(r.actuation.coupling))
              << strf("%9d", r.actuation.free_force_dim) << "  " << strf("%-9s", yes(r.hover.statically_hoverable)) << "  "
              << strf("%-9s", margin.c_str()) << "  " << robust << "/" << n << "     " << core::to_string(r.robustness) << "\n";
    csv << v << "," << r.actuation.rank_F1 << "," << r.actuation.rank_F2 << "," << r.actuation.rank_F << ","
        << core::to_string(r.actuation.coupling) << "," << r.actuation.free_force_dim << ","
        << (r.hover.statically_hoverable ? "true" : "false") << "," << margin << "," << robust << ","
        << core::to_string(r.robustness) << "\n";
  }
  csv.close();
  if (!csv) return error("writing " + csv_path + " failed");
  std::cout << "wrote " << csv_path << "\n";
  return 0;
}

}  // namespace

void add_analyze_command(CLI::App& app, AnalyzeOptions& o) {
  CLI::App* cmd = app.add_subcommand("analyze",
                                     "Actuation analysis of an airframe (seed 000): F1, F2, coupling class FC/PC/UC, D1/D2/D3,\n"
                                     "static hoverability decided by linear programs, preferential direction d*, hover input,\n"
                                     "and robustness to the loss of one (or, with --pairs, two) more rotors.\n"
                                     "Sweep mode (--family, --sweep) tabulates the verdicts across one generator parameter.");
  cmd->add_option("airframe", o.airframe, "Shipped airframe name (e.g. tilt-hex, see airframes/) or a path to a YAML file");
  cmd->add_option("--lose", o.lose, "Rotors failed before the analysis, 1-based, comma separated (e.g. 1,4)")->delimiter(',');
  cmd->add_flag("--pairs", o.pairs, "Also analyze every loss of two more rotors");
  cmd->add_flag("--json", o.json, "Print one JSON object (schema: docs/analyze-json.md)");
  cmd->add_option("--family", o.family, "Sweep: generator family (hexarotor, tilted_multirotor, dual_tilt_hexarotor)");
  cmd->add_option("--sweep", o.sweep, "Sweep: NAME=START:STOP:STEP, angles in degrees (e.g. beta=-60:60:5)");
  cmd->add_option("--base", o.base,
                  "Sweep: airframe whose mass, propulsion and other angles are kept\n"
                  "(default tilt-hex, tilted-quad or fast-hex for the family)");
  cmd->add_option(
         "--alpha",
         [&o](const CLI::results_t& r) {
           o.set.push_back("alpha=" + r[0]);
           return true;
         },
         "Sweep: fix alpha [deg]")
      ->type_name("DEG");
  cmd->add_option(
         "--beta",
         [&o](const CLI::results_t& r) {
           o.set.push_back("beta=" + r[0]);
           return true;
         },
         "Sweep: fix beta [deg]")
      ->type_name("DEG");
  cmd->add_option(
         "--gamma",
         [&o](const CLI::results_t& r) {
           o.set.push_back("gamma=" + r[0]);
           return true;
         },
         "Sweep: fix gamma [deg] (hexarotor)")
      ->type_name("DEG");
  cmd->add_option(
         "--phi",
         [&o](const CLI::results_t& r) {
           o.set.push_back("phi=" + r[0]);
           return true;
         },
         "Sweep: fix phi [deg] (tilted_multirotor)")
      ->type_name("DEG");
  cmd->add_option("--set", o.set, "Sweep: fix any generator parameter, NAME=VALUE (e.g. arm_length_m=0.3)");
  cmd->add_option("--csv", o.csv, "Sweep: CSV output path (default sweep-FAMILY-NAME.csv)");
}

int run_analyze(const AnalyzeOptions& o, const std::string& airframes_dir) {
  try {
    const bool sweep = !o.family.empty() || !o.sweep.empty();
    if (sweep) {
      if (o.family.empty() || o.sweep.empty()) return error("a sweep needs both --family and --sweep");
      if (!o.airframe.empty()) return error("give either an AIRFRAME or --family/--sweep, not both (use --base)");
      if (o.json || o.pairs || !o.lose.empty()) return error("--json, --pairs and --lose do not apply to a sweep");
      return run_sweep(o, airframes_dir);
    }
    if (o.airframe.empty()) return error("missing AIRFRAME (e.g. hil analyze tilt-hex); see --help");
    if (!o.set.empty() || !o.csv.empty() || !o.base.empty()) {
      return error("--alpha/--beta/--gamma/--phi/--set/--csv/--base apply to a sweep (--family, --sweep)");
    }
    return run_single(o, airframes_dir);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  } catch (const std::invalid_argument& e) {
    return error(e.what());
  }
}

}  // namespace hil::cli
