// Drill faults and failsafe settings in YAML (docs/drills.md), shared by the drill file and
// the run configuration, which carries the schedule to every node.
#pragma once

#include <yaml-cpp/yaml.h>

#include "hil/config/run_config.hpp"
#include "hil/config/run_nodes.hpp"
#include "yaml_fields.hpp"

namespace hil::config::detail {

inline const FaultKindInfo* fault_named(const std::string& name) {
  for (const auto& k : kFaultKinds) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

inline std::string fault_kinds() {
  std::string out;
  for (const auto& k : kFaultKinds) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

// A list of 1-based rotor numbers, e.g. [1, 4], returned 0-based; each at most `n_rotors`
// and listed once.
inline std::vector<int> read_rotor_numbers(const YAML::Node& r, const Where& w, int n_rotors, bool may_be_empty) {
  if (!r.IsSequence() || (r.size() == 0 && !may_be_empty)) fail(w, "expected a list of rotor numbers (1-based), e.g. [1]");
  std::vector<int> rotors;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double k = Map::to_number(r[i], w);
    require(k >= 1 && k <= n_rotors && k == std::floor(k), w,
            "rotor " + fmt(k) + " does not exist (the airframe has rotors 1 to " + std::to_string(n_rotors) + ")");
    require(std::find(rotors.begin(), rotors.end(), static_cast<int>(k) - 1) == rotors.end(), w,
            "rotor " + fmt(k) + " is listed twice");
    rotors.push_back(static_cast<int>(k) - 1);
  }
  return rotors;
}

// `n_rotors` bounds the 1-based rotor numbers; `path` is e.g. "faults[2]".
inline Fault read_fault(const YAML::Node& node, const std::string& source, const std::string& path, int n_rotors) {
  std::vector<std::string> any_kind = {"at_s", "kind", "rotors", "node"};  // every key some kind takes
  for (const auto& k : kFaultKinds) {
    for (const char* key : {k.value_key, k.duration_key}) {
      if (key != nullptr && std::find(any_kind.begin(), any_kind.end(), key) == any_kind.end()) any_kind.push_back(key);
    }
  }
  const Map probe(node, source, path, any_kind);
  const std::string kind = probe.text("kind");
  const FaultKindInfo* spec = fault_named(kind);
  if (spec == nullptr) fail(probe.where("kind"), "unknown fault kind '" + kind + "' (one of: " + fault_kinds() + ")");
  std::vector<std::string> allowed = {"at_s", "kind"};
  if (spec->rotors) allowed.push_back("rotors");
  if (spec->node) allowed.push_back("node");
  if (spec->value_key) allowed.push_back(spec->value_key);
  if (spec->duration_key) allowed.push_back(spec->duration_key);
  const Map m(node, source, path, allowed);  // refuses keys that do not apply to this kind
  Fault f;
  f.kind = spec->kind;
  f.t_s = m.number("at_s");
  require(f.t_s >= 0, m.where("at_s"), "must be >= 0 s, got " + fmt(f.t_s));
  if (spec->rotors) {
    f.rotors = read_rotor_numbers(m.get("rotors"), m.where("rotors"), n_rotors, false);
  }
  if (spec->node) {
    f.node = m.text("node");
    const RunNode* n = run_node(f.node);
    require(n != nullptr && (n->may_be_faulted || f.node == "plant") && esc_rotor(f.node) <= n_rotors, m.where("node"),
            "expected " + run_nodes_with(&RunNode::may_be_faulted, ", ") + " or esc1..esc" + std::to_string(n_rotors) + ", got '" +
                f.node + "'");
    require(n->may_be_faulted, m.where("node"), "the plant owns simulation time and cannot be killed in a drill");
  }
  if (spec->value_key) {
    f.value = m.number(spec->value_key);
    const std::string key = spec->value_key;
    if (key == "thrust_fraction" || key == "rate") {
      require(f.value >= 0 && f.value <= 1, m.where(key), "must be in [0, 1], got " + fmt(f.value));
    } else if (key == "delay_s") {
      require(f.value >= 0 && f.value <= 0.4, m.where(key), "must be in [0, 0.4] s, got " + fmt(f.value));
    } else {
      require(f.value >= 0 && f.value <= 100, m.where(key), "must be in [0, 100], got " + fmt(f.value));
    }
  }
  if (spec->duration_key) {
    f.duration_s = m.number_or(spec->duration_key, 0.0);
    require(f.duration_s >= 0, m.where(spec->duration_key), "must be >= 0 s, got " + fmt(f.duration_s));
  }
  return f;
}

inline void emit_fault(YAML::Emitter& e, const Fault& f) {
  const FaultKindInfo& s = fault_info(f.kind);
  e << YAML::Flow << YAML::BeginMap << YAML::Key << "at_s" << YAML::Value << f.t_s << YAML::Key << "kind" << YAML::Value
    << s.name;
  if (s.rotors) {
    e << YAML::Key << "rotors" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int r : f.rotors) e << r + 1;
    e << YAML::EndSeq;
  }
  if (s.node) e << YAML::Key << "node" << YAML::Value << f.node;
  if (s.value_key) e << YAML::Key << s.value_key << YAML::Value << f.value;
  if (s.duration_key) e << YAML::Key << s.duration_key << YAML::Value << f.duration_s;
  e << YAML::EndMap;
}

// `key:` and the schedule, a fault a line.
inline void emit_faults(YAML::Emitter& e, const char* key, const std::vector<Fault>& faults) {
  e << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (const Fault& f : faults) emit_fault(e, f);
  e << YAML::EndSeq;
}

// wiring: hil or sil; time_mode: lockstep or realtime (run configuration, drill and campaign files).
inline Wiring read_wiring(const Map& m, const std::string& key) {
  const std::string w = m.text(key);
  if (w == "hil") return Wiring::kHil;
  if (w != "sil") fail(m.where(key), "expected hil or sil, got '" + w + "'");
  return Wiring::kSil;
}
inline TimeMode read_time_mode(const Map& m, const std::string& key) {
  const std::string t = m.text(key);
  if (t == "realtime") return TimeMode::kRealtime;
  if (t != "lockstep") fail(m.where(key), "expected lockstep or realtime, got '" + t + "'");
  return TimeMode::kLockstep;
}

inline core::StopOpposite read_stop_opposite(const Map& m, const std::string& key) {
  const std::string v = m.text(key);
  if (v == "auto") return core::StopOpposite::kAuto;
  if (v == "always") return core::StopOpposite::kAlways;
  if (v == "never") return core::StopOpposite::kNever;
  fail(m.where(key), "expected auto, always or never, got '" + v + "'");
}

// The failed controller's allocation (core/controller.hpp AllocationMethod, issue 13).
inline core::AllocationMethod read_allocation(const Map& m, const std::string& key) {
  const std::string v = m.text(key);
  if (v == "thesis") return core::AllocationMethod::kThesis;
  if (v == "limits") return core::AllocationMethod::kLimits;
  fail(m.where(key), "expected thesis or limits, got '" + v + "'");
}

}  // namespace hil::config::detail
