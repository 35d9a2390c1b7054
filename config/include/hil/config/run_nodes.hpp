// The processes a run is made of, stated once: each node's name (as logs, drill faults,
// --remote and `hil node` name it), its program, whether it is a DDS participant or a node
// of the CAN bus only, where it runs when the CAN segment is split off into the vcan
// sandbox, and how it ends. The launcher, the fault schedule, the drill and run
// configuration files read it; node::NodeName (node/wiring.hpp) names its DDS nodes.
#pragma once

#include <cstdlib>
#include <string>

namespace hil::config {

struct RunNode {
  const char* name;        // "esc" stands for escN (rotor N, 1-based); "escs": every ESC in one process
  const char* executable;  // beside `hil`
  bool dds;                // a DDS participant of the run
  bool on_can_bus;         // in the CAN segment (the vcan sandbox when split off)
  bool may_be_remote;      // may be started by hand (`hil node`, --remote, config remote_nodes)
  bool may_be_faulted;     // a drill may kill or freeze it (process_kill, process_freeze)
  bool stops_the_clock;    // while it is down the lockstep clock stands (the plant waits for it)
  bool ends_with_plant;    // ends by itself once the plant has ended; the others run until told
};

inline constexpr RunNode kRunNodes[] = {
    // name            program               dds    bus    remote faulted clock  ends
    {"plant",          "hil-plant",          true,  false, false, false,  false, false},
    {"controller",     "hil-controller",     true,  false, true,  true,   true,  true},
    {"can_bridge",     "hil-can-bridge",     true,  true,  true,  true,   true,  true},
    {"ground_station", "hil-ground-station", true,  false, true,  true,   false, false},
    {"escs",           "hil-virtual-esc",    false, true,  false, false,  false, false},
    {"esc",            "hil-virtual-esc",    false, true,  false, true,   false, false},
};

// The row of a process name ("esc3" is an "esc"), or nullptr. An escN name must be canonical
// ("esc3", not "esc03") and N >= 1; its range is the airframe's (esc_rotor).
inline const RunNode* run_node(const std::string& name) {
  std::string kind = name;
  if (name.size() > 3 && name.rfind("esc", 0) == 0 && name != "escs") {
    const int k = std::atoi(name.c_str() + 3);
    if (k < 1 || name != "esc" + std::to_string(k)) return nullptr;
    kind = "esc";
  }
  for (const RunNode& n : kRunNodes) {
    if (kind == n.name) return &n;
  }
  return nullptr;
}

// escN's rotor, 1-based (0 for any other name).
inline int esc_rotor(const std::string& name) {
  const RunNode* n = run_node(name);
  return n != nullptr && std::string(n->name) == "esc" ? std::atoi(name.c_str() + 3) : 0;
}

// The names of the nodes with `property` (escN aside), e.g. "controller, can_bridge or
// ground_station"; `last` joins the last one ("or", or "," when the caller adds more).
inline std::string run_nodes_with(bool RunNode::*property, const std::string& last = " or ") {
  std::string out, pending;
  for (const RunNode& n : kRunNodes) {
    if (!(n.*property) || std::string(n.name) == "esc") continue;
    if (!pending.empty()) out += (out.empty() ? "" : ", ") + pending;
    pending = n.name;
  }
  return out.empty() ? pending : out + last + pending;
}

}  // namespace hil::config
