#include "hil/config/run_config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <functional>
#include <regex>
#include <type_traits>

#include "fault_yaml.hpp"
#include "hil/config/run_nodes.hpp"
#include "yaml_fields.hpp"

namespace hil::config {

using namespace detail;

const char* to_string(TimeMode m) { return m == TimeMode::kLockstep ? "lockstep" : "realtime"; }
const char* to_string(Wiring w) { return w == Wiring::kSil ? "sil" : "hil"; }
const char* to_string(FaultKind k) { return fault_info(k).name; }

namespace {

Eigen::Quaterniond read_quaternion(const Map& m, const std::string& key) {
  const YAML::Node n = m.get(key);
  if (!n.IsSequence() || n.size() != 4) fail(m.where(key), "expected [w, x, y, z]");
  double v[4];
  for (int i = 0; i < 4; ++i) v[i] = Map::to_number(n[i], m.where(key));
  Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  require(std::abs(q.norm() - 1.0) < 1e-6, m.where(key), "quaternion must have unit norm, got " + fmt(q.norm()));
  return q.normalized();
}

template <class T>
void emit_vec(YAML::Emitter& e, const char* key, const T& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i) e << v[i];
  e << YAML::EndSeq;
}

// A list of DroneCAN node ids (1-127).
std::vector<int> read_node_ids(const Map& m, const std::string& key) {
  const YAML::Node r = m.get(key);
  if (!r.IsSequence()) fail(m.where(key), "expected a list of DroneCAN node ids (1-127)");
  std::vector<int> ids;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double v = Map::to_number(r[i], m.where(key));
    require(v >= 1 && v <= 127 && v == std::floor(v), m.where(key),
            "entry " + std::to_string(i + 1) + ": DroneCAN node ids are whole numbers 1-127, got " + fmt(v));
    ids.push_back(static_cast<int>(v));
  }
  return ids;
}

// config.yaml's key table, in the file's order: the rates check against control_rate_hz.
using RunField = Field<RunConfig>;

RunField quaternion(const char* key, Eigen::Quaterniond RunConfig::*member) {
  return {key,
          [=](const Map& m, const char* k, RunConfig& c) {
            if (m.has(k)) c.*member = read_quaternion(m, k);
          },
          [=](YAML::Emitter& e, const char* k, const RunConfig& c) {
            const Eigen::Quaterniond& q = c.*member;
            emit_vec(e, k, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
          }};
}

// A list (of node names, node ids, rotors) written in flow style, and only when not empty.
template <class T>
RunField list(const char* key, std::vector<T> RunConfig::*member,
              std::function<std::vector<T>(const Map&, const char*, const RunConfig&)> read, int written_offset = 0) {
  return {key,
          [=](const Map& m, const char* k, RunConfig& c) {
            if (m.has(k)) c.*member = read(m, k, c);
          },
          [=](YAML::Emitter& e, const char* k, const RunConfig& c) {
            if ((c.*member).empty()) return;
            e << YAML::Key << k << YAML::Value << YAML::Flow << YAML::BeginSeq;
            for (const T& v : c.*member) {
              if constexpr (std::is_same_v<T, int>) {
                e << v + written_offset;
              } else {
                e << v;
              }
            }
            e << YAML::EndSeq;
          }};
}

std::vector<std::string> read_remote_nodes(const Map& m, const char* key, const RunConfig&) {
  const YAML::Node r = m.get(key);
  if (!r.IsSequence()) fail(m.where(key), "expected a list of node names");
  std::vector<std::string> names;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const std::string n = r[i].IsScalar() ? r[i].as<std::string>() : "";
    const RunNode* node = run_node(n);
    require(node != nullptr && node->may_be_remote, m.where(key),
            "entry " + std::to_string(i + 1) + ": '" + n + "' is not " + run_nodes_with(&RunNode::may_be_remote));
    names.push_back(n);
  }
  return names;
}

std::vector<int> read_hil_rotors(const Map& m, const char* key, const RunConfig& c) {
  require(c.wiring == Wiring::kHil, m.where(key), "applies to HIL runs only (wiring: hil): SIL has no ESCs");
  return read_rotor_numbers(m.get(key), m.where(key), core::kMaxRotors, true);
}

bool valid_motor_wiring(const std::string& w) {
  if (w.empty()) return true;
  if (!std::regex_match(w, std::regex(R"(tcp:\d{1,3}(\.\d{1,3}){3}:\d{1,5})"))) return false;
  const int port = std::stoi(w.substr(w.rfind(':') + 1));
  return port >= 1 && port <= 65535;
}

// The run, its vehicle and sensor (the first rows of the file).
std::vector<RunField> run_and_vehicle_fields() {
  using C = RunConfig;
  return {
      text("airframe", &C::airframe_path, true, true),
      text("manoeuvre", &C::manoeuvre, false, true),
      text("run_dir", &C::run_dir, true, true),
      number("domain_id", &C::domain_id,
             [](double v, const C&) { return unless(v >= 0 && v <= 232 && whole(v), "DDS domain id must be a whole number 0-232, got " + fmt(v)); },
             IfAbsent::kFail),
      choice("time_mode", &C::time_mode, read_time_mode, true),
      boolean("realtime_override", &C::realtime_override, false),
      choice("wiring", &C::wiring, read_wiring),
      number("duration_s", &C::duration_s,
             [](double v, const C&) { return unless(v > 0 && v <= 86400, "must be in (0, 86400] s, got " + fmt(v)); }, IfAbsent::kFail),
      number("seed", &C::seed, [](double v, const C&) { return unless(v >= 0 && whole(v), "must be a whole number >= 0"); }),
      number("control_rate_hz", &C::control_rate_hz, [](double v, const C&) { return unless(v >= 10 && v <= 10000, "must be 10-10000 Hz"); }),
      number("physics_rate_hz", &C::physics_rate_hz,
             [](double v, const C& c) {
               const double ratio = v / c.control_rate_hz;
               return unless(v >= 1000 && std::abs(ratio - std::round(ratio)) < 1e-9,
                             "must be >= 1000 Hz and a whole multiple of control_rate_hz, got " + fmt(v));
             }),
      number("ground_z_m", &C::ground_z_m, [](double, const C&) { return std::string(); }),
      vec3("p0_W_m", &C::p0_W_m),
      vec3("v0_W_mps", &C::v0_W_mps),
      quaternion("q0_WB", &C::q0_WB),
      vec3("omega0_B_radps", &C::omega0_B_radps),
      boolean("start_at_hover_speed", &C::start_at_hover_speed),
      vec3("p_ref_W_m", &C::p_ref_W_m),
      quaternion("q_ref_WR", &C::q_ref_WR),
      number("sensor_rate_hz", &C::sensor_rate_hz,
             [](double v, const C& c) { return unless(v > 0 && v <= c.control_rate_hz, "must be > 0 and at most control_rate_hz"); }),
      number("sensor_delay_s", &C::sensor_delay_s, [](double v, const C&) { return unless(v >= 0 && v < 0.5, "must be in [0, 0.5) s"); }),
      number("sensor_noise_scale", &C::sensor_noise_scale, [](double v, const C&) { return unless(v >= 0, "must be >= 0"); }),
      number("motor_quantization_bits", &C::motor_quantization_bits,
             [](double v, const C&) { return unless(v >= 0 && v <= 24 && whole(v), "must be 0-24"); }),
      boolean("motor_noise", &C::motor_noise),
  };
}

// The bus, the nodes, the drill (the file's last rows).
std::vector<RunField> bus_node_and_drill_fields() {
  using C = RunConfig;
  return {
      text("can_iface", &C::can_iface, false, true,
           [](const std::string& v) { return unless(!v.empty() && v.size() < 16, "must be an interface name (1-15 characters)"); }),
      number("bridge_node_id", &C::bridge_node_id,
             [](double v, const C&) { return unless(v >= 1 && v <= 127, "DroneCAN node ids are 1-127"); }),
      number("esc_node_id_base", &C::esc_node_id_base,
             [](double v, const C&) { return unless(v >= 1 && v + 15 <= 127, "ESC node ids base..base+15 must be within 1-127"); }),
      boolean("raw_command", &C::raw_command),
      number("esc_status_rate_hz", &C::esc_status_rate_hz,
             [](double v, const C& c) { return unless(v > 0 && v <= c.control_rate_hz, "must be > 0 and at most control_rate_hz"); }),
      text("motor_wiring", &C::motor_wiring, false, false, [](const std::string& v) {  // SIL logs unchanged
        return unless(valid_motor_wiring(v), "must be tcp:ADDR:PORT (an IPv4 address, port 1-65535), or absent for the run's Unix socket, got '" +
                                                 v + "'");
      }),
      text("security_dir", &C::security_dir, false, false, [](const std::string& v) {  // insecure logs unchanged
        return unless(v.empty() || v[0] == '/',
                      "must be an absolute path (a directory made by `hil security init`), or absent for no DDS Security, got '" + v + "'");
      }),
      list<std::string>("remote_nodes", &C::remote_nodes, read_remote_nodes),  // single-host logs unchanged
      list<int>("esc_command_sources", &C::esc_command_sources,
                [](const Map& m, const char* k, const C&) { return read_node_ids(m, k); }),
      list<int>("unwired_rotors", &C::unwired_rotors, read_hil_rotors, 1),  // runs with every ESC wired unchanged
      list<int>("foreign_escs", &C::foreign_escs, read_hil_rotors, 1),
      text("controller_command", &C::controller_command),  // runs of hil-controller unchanged
      text("controller_version", &C::controller_version),
      number("peer_timeout_s", &C::peer_timeout_s, [](double v, const C&) { return unless(v > 0 && v <= 600, "must be in (0, 600] s"); }),
      number("ready_timeout_s", &C::ready_timeout_s,
             [](double v, const C&) { return unless(v >= 1 && v <= 3600, "must be in [1, 3600] s"); }),
      number("discovery_announcement_s", &C::discovery_announcement_s,
             [](double v, const C&) { return unless(v >= 0.05 && v <= 60, "must be in [0.05, 60] s"); }),
      boolean("ground_station", &C::ground_station),
      boolean("replay", &C::replay, false),
      text("drill", &C::drill),
      optional_choice("stop_opposite", &C::stop_opposite, read_stop_opposite),
      optional_choice("failsafe_allocation", &C::failsafe_allocation, read_allocation),
      boolean("hold_position_on_failure", &C::hold_position_on_failure),
      {"faults",
       [](const Map& m, const char* k, C& c) {
         if (!m.has(k)) return;
         const YAML::Node f = m.get(k);
         if (!f.IsSequence()) fail(m.where(k), "expected a list of faults");
         for (std::size_t i = 0; i < f.size(); ++i)
           c.faults.push_back(read_fault(f[i], m.source(), std::string(k) + "[" + std::to_string(i) + "]", core::kMaxRotors));
       },
       [](YAML::Emitter& e, const char* k, const C& c) { emit_faults(e, k, c.faults); }},
  };
}

const std::vector<RunField>& run_config_fields() {
  static const std::vector<RunField> fields = [] {
    std::vector<RunField> all = run_and_vehicle_fields();
    for (RunField& f : bus_node_and_drill_fields()) all.push_back(std::move(f));
    return all;
  }();
  return fields;
}

}  // namespace

RunConfig load_run_config(const std::string& path) {
  const YAML::Node root = load_yaml_file(path, "the run configuration");
  RunConfig c;
  const Map m = read_fields(root, path, "", run_config_fields(), c);
  if (const std::string why = foreign_esc_conflict(c); !why.empty()) fail(m.where("foreign_escs"), why);
  return c;
}

std::string fault_text(const Fault& f) {
  std::string s = to_string(f.kind);
  for (std::size_t i = 0; i < f.rotors.size(); ++i) s += (i == 0 ? " rotor " : ",") + std::to_string(f.rotors[i] + 1);
  if (!f.node.empty()) s += " " + f.node;
  if (f.info().duration_key != nullptr && f.duration_s > 0.0) s += " for " + fmt(f.duration_s) + " s";
  return s;
}

std::string foreign_esc_conflict(const RunConfig& rc) {
  if (!rc.foreign_escs.empty() && rc.time_mode == TimeMode::kLockstep)
    return "foreign ESCs run on their own clock, not the simulation's: they need real time (time_mode realtime, --realtime)";
  const auto foreign = [&](int r) { return std::find(rc.foreign_escs.begin(), rc.foreign_escs.end(), r) != rc.foreign_escs.end(); };
  for (const Fault& f : rc.faults) {
    for (const int r : f.rotors) {
      if (foreign(r) && f.is_rotor())
        return std::string(to_string(f.kind)) + " on rotor " + std::to_string(r + 1) +
               ": its ESC is foreign (foreign_escs): the run cannot carry the fault out";
    }
    for (const int r : rc.foreign_escs) {
      if (f.node == "esc" + std::to_string(r + 1))
        return std::string(to_string(f.kind)) + " of " + f.node + ": its ESC is foreign (foreign_escs): the run does not start it";
    }
  }
  return "";
}

void save_run_config(const RunConfig& c, const std::string& path) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  write_fields(e, run_config_fields(), c);
  e << YAML::EndMap;
  std::ofstream out(path);
  out << "# hil run configuration (written by hil fly; every node of the run reads it)\n" << e.c_str() << "\n";
  if (!out) throw ConfigError(path + ": cannot write the run configuration");
}

}  // namespace hil::config
