#include "hil/config/run_config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>

#include "fault_yaml.hpp"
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

}  // namespace

RunConfig load_run_config(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the run configuration");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  const Map m(root, path, "",
              {"airframe",
               "manoeuvre",
               "run_dir",
               "domain_id",
               "time_mode",
               "wiring",
               "duration_s",
               "seed",
               "control_rate_hz",
               "physics_rate_hz",
               "ground_z_m",
               "p0_W_m",
               "v0_W_mps",
               "q0_WB",
               "omega0_B_radps",
               "start_at_hover_speed",
               "p_ref_W_m",
               "q_ref_WR",
               "sensor_rate_hz",
               "sensor_delay_s",
               "sensor_noise_scale",
               "motor_quantization_bits",
               "motor_noise",
               "peer_timeout_s",
               "ready_timeout_s",
               "discovery_announcement_s",
               "ground_station",
               "replay",
               "can_iface",
               "bridge_node_id",
               "esc_node_id_base",
               "raw_command",
               "esc_status_rate_hz",
               "motor_wiring",
               "security_dir",
               "remote_nodes",
               "esc_command_sources",
               "unwired_rotors",
               "foreign_escs",
               "controller_command",
               "controller_version",
               "drill",
               "faults",
               "stop_opposite",
               "hold_position_on_failure",
               "failsafe_allocation",
               "realtime_override"});
  RunConfig c;
  c.airframe_path = m.text("airframe");
  c.manoeuvre = m.has("manoeuvre") ? m.text("manoeuvre") : c.manoeuvre;
  c.run_dir = m.text("run_dir");
  const double domain = m.number("domain_id");
  require(domain >= 0 && domain <= 232 && domain == std::floor(domain), m.where("domain_id"),
          "DDS domain id must be a whole number 0-232, got " + fmt(domain));
  c.domain_id = static_cast<std::uint32_t>(domain);
  c.time_mode = read_time_mode(m, "time_mode");
  if (m.has("realtime_override")) c.realtime_override = m.get("realtime_override").as<bool>();
  if (m.has("wiring")) c.wiring = read_wiring(m, "wiring");
  c.duration_s = m.number("duration_s");
  require(c.duration_s > 0 && c.duration_s <= 86400, m.where("duration_s"), "must be in (0, 86400] s, got " + fmt(c.duration_s));
  const double seed = m.number_or("seed", 1);
  require(seed >= 0 && seed == std::floor(seed), m.where("seed"), "must be a whole number >= 0");
  c.seed = static_cast<std::uint64_t>(seed);
  c.control_rate_hz = m.number_or("control_rate_hz", c.control_rate_hz);
  require(c.control_rate_hz >= 10 && c.control_rate_hz <= 10000, m.where("control_rate_hz"), "must be 10-10000 Hz");
  c.physics_rate_hz = m.number_or("physics_rate_hz", c.physics_rate_hz);
  const double ratio = c.physics_rate_hz / c.control_rate_hz;
  require(c.physics_rate_hz >= 1000 && std::abs(ratio - std::round(ratio)) < 1e-9, m.where("physics_rate_hz"),
          "must be >= 1000 Hz and a whole multiple of control_rate_hz, got " + fmt(c.physics_rate_hz));
  c.ground_z_m = m.number_or("ground_z_m", c.ground_z_m);
  if (m.has("p0_W_m")) c.p0_W_m = m.vec3("p0_W_m");
  if (m.has("v0_W_mps")) c.v0_W_mps = m.vec3("v0_W_mps");
  if (m.has("q0_WB")) c.q0_WB = read_quaternion(m, "q0_WB");
  if (m.has("omega0_B_radps")) c.omega0_B_radps = m.vec3("omega0_B_radps");
  if (m.has("start_at_hover_speed")) c.start_at_hover_speed = m.get("start_at_hover_speed").as<bool>();
  if (m.has("p_ref_W_m")) c.p_ref_W_m = m.vec3("p_ref_W_m");
  if (m.has("q_ref_WR")) c.q_ref_WR = read_quaternion(m, "q_ref_WR");
  c.sensor_rate_hz = m.number_or("sensor_rate_hz", c.sensor_rate_hz);
  require(c.sensor_rate_hz > 0 && c.sensor_rate_hz <= c.control_rate_hz, m.where("sensor_rate_hz"),
          "must be > 0 and at most control_rate_hz");
  c.sensor_delay_s = m.number_or("sensor_delay_s", c.sensor_delay_s);
  require(c.sensor_delay_s >= 0 && c.sensor_delay_s < 0.5, m.where("sensor_delay_s"), "must be in [0, 0.5) s");
  c.sensor_noise_scale = m.number_or("sensor_noise_scale", c.sensor_noise_scale);
  require(c.sensor_noise_scale >= 0, m.where("sensor_noise_scale"), "must be >= 0");
  const double bits = m.number_or("motor_quantization_bits", c.motor_quantization_bits);
  require(bits >= 0 && bits <= 24 && bits == std::floor(bits), m.where("motor_quantization_bits"), "must be 0-24");
  c.motor_quantization_bits = static_cast<int>(bits);
  if (m.has("motor_noise")) c.motor_noise = m.get("motor_noise").as<bool>();
  if (m.has("can_iface")) c.can_iface = m.text("can_iface");
  require(!c.can_iface.empty() && c.can_iface.size() < 16, m.where("can_iface"), "must be an interface name (1-15 characters)");
  c.bridge_node_id = static_cast<int>(m.number_or("bridge_node_id", c.bridge_node_id));
  require(c.bridge_node_id >= 1 && c.bridge_node_id <= 127, m.where("bridge_node_id"), "DroneCAN node ids are 1-127");
  c.esc_node_id_base = static_cast<int>(m.number_or("esc_node_id_base", c.esc_node_id_base));
  require(c.esc_node_id_base >= 1 && c.esc_node_id_base + 15 <= 127, m.where("esc_node_id_base"),
          "ESC node ids base..base+15 must be within 1-127");
  if (m.has("raw_command")) c.raw_command = m.get("raw_command").as<bool>();
  if (m.has("motor_wiring")) c.motor_wiring = m.text("motor_wiring");
  const auto wiring_port = [](const std::string& w) { return std::stoi(w.substr(w.rfind(':') + 1)); };
  require(c.motor_wiring.empty() || (std::regex_match(c.motor_wiring, std::regex(R"(tcp:\d{1,3}(\.\d{1,3}){3}:\d{1,5})")) &&
                                     wiring_port(c.motor_wiring) >= 1 && wiring_port(c.motor_wiring) <= 65535),
          m.where("motor_wiring"), "must be tcp:ADDR:PORT (an IPv4 address, port 1-65535), or absent for the run's Unix socket, got '" +
              c.motor_wiring + "'");
  if (m.has("security_dir")) c.security_dir = m.text("security_dir");
  require(c.security_dir.empty() || c.security_dir[0] == '/', m.where("security_dir"),
          "must be an absolute path (a directory made by `hil security init`), or absent for no DDS Security, got '" +
              c.security_dir + "'");
  if (m.has("remote_nodes")) {
    const YAML::Node r = m.get("remote_nodes");
    if (!r.IsSequence()) fail(m.where("remote_nodes"), "expected a list of node names");
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string n = r[i].IsScalar() ? r[i].as<std::string>() : "";
      require(n == "controller" || n == "can_bridge" || n == "ground_station", m.where("remote_nodes"),
              "entry " + std::to_string(i + 1) + ": '" + n + "' is not controller, can_bridge or ground_station");
      c.remote_nodes.push_back(n);
    }
  }
  if (m.has("esc_command_sources")) c.esc_command_sources = read_node_ids(m, "esc_command_sources");
  for (const auto& [key, rotors] : {std::pair{"unwired_rotors", &c.unwired_rotors}, std::pair{"foreign_escs", &c.foreign_escs}}) {
    if (!m.has(key)) continue;
    require(c.wiring == Wiring::kHil, m.where(key), "applies to HIL runs only (wiring: hil): SIL has no ESCs");
    *rotors = read_rotor_numbers(m.get(key), m.where(key), core::kMaxRotors, true);
  }
  if (m.has("controller_command")) c.controller_command = m.text("controller_command");
  if (m.has("controller_version")) c.controller_version = m.text("controller_version");
  c.esc_status_rate_hz = m.number_or("esc_status_rate_hz", c.esc_status_rate_hz);
  require(c.esc_status_rate_hz > 0 && c.esc_status_rate_hz <= c.control_rate_hz, m.where("esc_status_rate_hz"),
          "must be > 0 and at most control_rate_hz");
  c.peer_timeout_s = m.number_or("peer_timeout_s", c.peer_timeout_s);
  require(c.peer_timeout_s > 0 && c.peer_timeout_s <= 600, m.where("peer_timeout_s"), "must be in (0, 600] s");
  c.ready_timeout_s = m.number_or("ready_timeout_s", c.ready_timeout_s);
  require(c.ready_timeout_s >= 1 && c.ready_timeout_s <= 3600, m.where("ready_timeout_s"), "must be in [1, 3600] s");
  c.discovery_announcement_s = m.number_or("discovery_announcement_s", c.discovery_announcement_s);
  require(c.discovery_announcement_s >= 0.05 && c.discovery_announcement_s <= 60, m.where("discovery_announcement_s"),
          "must be in [0.05, 60] s");
  if (m.has("ground_station")) c.ground_station = m.get("ground_station").as<bool>();
  if (m.has("replay")) c.replay = m.get("replay").as<bool>();
  if (m.has("drill")) c.drill = m.text("drill");
  if (m.has("faults")) {
    const YAML::Node f = m.get("faults");
    if (!f.IsSequence()) fail(m.where("faults"), "expected a list of faults");
    for (std::size_t i = 0; i < f.size(); ++i) {
      c.faults.push_back(read_fault(f[i], path, "faults[" + std::to_string(i) + "]", core::kMaxRotors));
    }
  }
  if (m.has("stop_opposite")) {
    read_stop_opposite(m, "stop_opposite");
    c.stop_opposite = m.text("stop_opposite");
  }
  if (m.has("hold_position_on_failure")) c.hold_position_on_failure = m.get("hold_position_on_failure").as<bool>();
  if (m.has("failsafe_allocation")) {
    read_allocation(m, "failsafe_allocation");
    c.failsafe_allocation = m.text("failsafe_allocation");
  }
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
  e << YAML::Key << "airframe" << YAML::Value << c.airframe_path;
  e << YAML::Key << "manoeuvre" << YAML::Value << c.manoeuvre;
  e << YAML::Key << "run_dir" << YAML::Value << c.run_dir;
  e << YAML::Key << "domain_id" << YAML::Value << c.domain_id;
  e << YAML::Key << "time_mode" << YAML::Value << to_string(c.time_mode);
  if (c.realtime_override) e << YAML::Key << "realtime_override" << YAML::Value << true;
  e << YAML::Key << "wiring" << YAML::Value << to_string(c.wiring);
  e << YAML::Key << "duration_s" << YAML::Value << c.duration_s;
  e << YAML::Key << "seed" << YAML::Value << c.seed;
  e << YAML::Key << "control_rate_hz" << YAML::Value << c.control_rate_hz;
  e << YAML::Key << "physics_rate_hz" << YAML::Value << c.physics_rate_hz;
  e << YAML::Key << "ground_z_m" << YAML::Value << c.ground_z_m;
  emit_vec(e, "p0_W_m", c.p0_W_m);
  emit_vec(e, "v0_W_mps", c.v0_W_mps);
  emit_vec(e, "q0_WB", Eigen::Vector4d(c.q0_WB.w(), c.q0_WB.x(), c.q0_WB.y(), c.q0_WB.z()));
  emit_vec(e, "omega0_B_radps", c.omega0_B_radps);
  e << YAML::Key << "start_at_hover_speed" << YAML::Value << c.start_at_hover_speed;
  emit_vec(e, "p_ref_W_m", c.p_ref_W_m);
  emit_vec(e, "q_ref_WR", Eigen::Vector4d(c.q_ref_WR.w(), c.q_ref_WR.x(), c.q_ref_WR.y(), c.q_ref_WR.z()));
  e << YAML::Key << "sensor_rate_hz" << YAML::Value << c.sensor_rate_hz;
  e << YAML::Key << "sensor_delay_s" << YAML::Value << c.sensor_delay_s;
  e << YAML::Key << "sensor_noise_scale" << YAML::Value << c.sensor_noise_scale;
  e << YAML::Key << "motor_quantization_bits" << YAML::Value << c.motor_quantization_bits;
  e << YAML::Key << "motor_noise" << YAML::Value << c.motor_noise;
  e << YAML::Key << "can_iface" << YAML::Value << c.can_iface;
  e << YAML::Key << "bridge_node_id" << YAML::Value << c.bridge_node_id;
  e << YAML::Key << "esc_node_id_base" << YAML::Value << c.esc_node_id_base;
  e << YAML::Key << "raw_command" << YAML::Value << c.raw_command;
  e << YAML::Key << "esc_status_rate_hz" << YAML::Value << c.esc_status_rate_hz;
  if (!c.motor_wiring.empty()) e << YAML::Key << "motor_wiring" << YAML::Value << c.motor_wiring;  // SIL logs unchanged
  if (!c.security_dir.empty()) e << YAML::Key << "security_dir" << YAML::Value << c.security_dir;  // insecure logs unchanged
  if (!c.remote_nodes.empty()) {  // single-host logs unchanged
    e << YAML::Key << "remote_nodes" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& n : c.remote_nodes) e << n;
    e << YAML::EndSeq;
  }
  if (!c.esc_command_sources.empty()) {  // logs of runs without an allow-list unchanged
    e << YAML::Key << "esc_command_sources" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const int n : c.esc_command_sources) e << n;
    e << YAML::EndSeq;
  }
  // Runs with every ESC wired unchanged.
  for (const auto& [key, rotors] : {std::pair{"unwired_rotors", &c.unwired_rotors}, std::pair{"foreign_escs", &c.foreign_escs}}) {
    if (rotors->empty()) continue;
    e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const int r : *rotors) e << r + 1;
    e << YAML::EndSeq;
  }
  // Runs of hil-controller unchanged.
  if (!c.controller_command.empty()) e << YAML::Key << "controller_command" << YAML::Value << c.controller_command;
  if (!c.controller_version.empty()) e << YAML::Key << "controller_version" << YAML::Value << c.controller_version;
  e << YAML::Key << "peer_timeout_s" << YAML::Value << c.peer_timeout_s;
  e << YAML::Key << "ready_timeout_s" << YAML::Value << c.ready_timeout_s;
  e << YAML::Key << "discovery_announcement_s" << YAML::Value << c.discovery_announcement_s;
  e << YAML::Key << "ground_station" << YAML::Value << c.ground_station;
  if (c.replay) e << YAML::Key << "replay" << YAML::Value << true;
  if (!c.drill.empty()) e << YAML::Key << "drill" << YAML::Value << c.drill;
  if (!c.stop_opposite.empty()) e << YAML::Key << "stop_opposite" << YAML::Value << c.stop_opposite;
  if (!c.failsafe_allocation.empty()) e << YAML::Key << "failsafe_allocation" << YAML::Value << c.failsafe_allocation;
  e << YAML::Key << "hold_position_on_failure" << YAML::Value << c.hold_position_on_failure;
  e << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (const Fault& f : c.faults) emit_fault(e, f);
  e << YAML::EndSeq;
  e << YAML::EndMap;
  std::ofstream out(path);
  out << "# hil run configuration (written by hil fly; every node of the run reads it)\n" << e.c_str() << "\n";
  if (!out) throw ConfigError(path + ": cannot write the run configuration");
}

}  // namespace hil::config
