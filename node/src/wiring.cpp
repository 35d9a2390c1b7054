#include "hil/node/wiring.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "hil/dds/topics.hpp"

namespace hil::node {

const char* to_string(NodeName n) {
  switch (n) {
    case NodeName::kPlant: return "plant";
    case NodeName::kController: return "controller";
    case NodeName::kCanBridge: return "can_bridge";
    case NodeName::kGroundStation: return "ground_station";
  }
  return "?";
}

std::optional<NodeName> node_named(const std::string& name) {
  for (int k = 0; k < kNodeNames; ++k) {
    if (name == to_string(static_cast<NodeName>(k))) return static_cast<NodeName>(k);
  }
  return std::nullopt;
}

std::string names(NodeSet s) {
  std::string out;
  for (int k = 0; k < kNodeNames; ++k) {
    if (s & (1u << k)) out += (out.empty() ? "" : ", ") + std::string(to_string(static_cast<NodeName>(k)));
  }
  return out.empty() ? "none" : out;
}

Wiring Wiring::of(config::Wiring wiring, bool ground_station, bool replay, bool rotors_on_telemetry) {
  namespace t = dds::topics;
  const NodeSet plant = bit(NodeName::kPlant), ctl = bit(NodeName::kController), gs = bit(NodeName::kGroundStation);
  const bool hil = wiring == config::Wiring::kHil;
  const NodeSet bridge = hil ? bit(NodeName::kCanBridge) : 0;
  // SIL: the plant runs the motors and reports them; HIL: the controller's commands go to
  // the CAN bridge, whose telemetry (from the virtual ESCs) is the plant's lockstep clock
  // handshake too. The ground station takes everything that is published.
  const NodeSet motors = hil ? bridge : plant;
  Wiring w;
  w.routes_ = {
      {t::kVehicleState, plant, 0},    {t::kStateMeasurement, plant, ctl},
      {t::kRotorCommand, ctl, static_cast<NodeSet>(motors | (hil && rotors_on_telemetry ? plant : 0))},
      {t::kEscTelemetry, motors, static_cast<NodeSet>(ctl | (hil ? plant : 0))},
      {t::kControllerStatus, ctl, 0},  {t::kRunEvent, static_cast<NodeSet>(plant | ctl | bridge), 0},
      {t::kCanFrames, bridge, 0},
  };
  w.nodes_ = static_cast<NodeSet>(plant | ctl | bridge | (ground_station ? gs : 0));
  for (Route& r : w.routes_) {
    if (ground_station && r.publishers != 0) r.takers |= gs;
  }
  if (replay) {
    const NodeSet recorder = ground_station ? gs : 0;
    for (Route& r : w.routes_) {
      if (r.publishers == 0) continue;
      r.publishers = 0;
      r.takers &= recorder;
    }
    w.nodes_ = recorder;
  }
  // Every node says where it is in its lifecycle, and hears every other.
  w.routes_.push_back({t::kNodeState, w.nodes_, w.nodes_});
  return w;
}

namespace {
const Route* find(const std::vector<Route>& routes, const char* topic) {
  for (const Route& r : routes) {
    if (std::strcmp(r.topic, topic) == 0) return &r;
  }
  return nullptr;
}
}  // namespace

bool Wiring::publishes(NodeName n, const char* topic) const {
  const Route* r = find(routes_, topic);
  return r != nullptr && (r->publishers & bit(n));
}
bool Wiring::takes(NodeName n, const char* topic) const {
  const Route* r = find(routes_, topic);
  return r != nullptr && (r->takers & bit(n));
}
int Wiring::publishers(const char* topic) const {
  const Route* r = find(routes_, topic);
  return r == nullptr ? 0 : std::popcount(r->publishers);
}
int Wiring::takers(const char* topic) const {
  const Route* r = find(routes_, topic);
  return r == nullptr ? 0 : std::popcount(r->takers);
}

namespace {
void add_unique(std::vector<std::string>& v, const char* s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

// What `n` publishes and takes in runs of `w` (with and without the ground station, live
// and replayed).
Grant grant_in(NodeName n, config::Wiring w) {
  Grant g;
  for (const bool gs : {true, false}) {
    for (const bool replay : {false, true}) {
      for (const bool telemetry : {false, true}) {
        const Wiring table = Wiring::of(w, gs, replay, telemetry);
        for (const Route& r : table.routes()) {
          if (r.publishers & bit(n)) add_unique(g.publish, r.topic);
          if (r.takers & bit(n)) add_unique(g.subscribe, r.topic);
        }
      }
    }
  }
  return g;
}

bool in_run(NodeName n, config::Wiring w) { return Wiring::of(w, true).has(n); }

bool one_identity(NodeName n) {
  return !in_run(n, config::Wiring::kSil) || grant_in(n, config::Wiring::kSil).publish == grant_in(n, config::Wiring::kHil).publish;
}
}  // namespace

std::string security_identity(NodeName n, config::Wiring w) {
  if (!in_run(n, w)) return "";
  if (one_identity(n)) return to_string(n);
  return std::string(to_string(n)) + "-" + config::to_string(w);
}

std::vector<std::string> node_identities() {
  std::vector<std::string> out;
  for (int k = 0; k < kNodeNames; ++k) {
    for (const auto w : {config::Wiring::kSil, config::Wiring::kHil}) {
      const std::string id = security_identity(static_cast<NodeName>(k), w);
      if (!id.empty() && std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
    }
  }
  return out;
}

std::optional<Grant> grant_of_identity(const std::string& identity) {
  for (int k = 0; k < kNodeNames; ++k) {
    const auto n = static_cast<NodeName>(k);
    Grant all;
    bool found = false;
    for (const auto w : {config::Wiring::kSil, config::Wiring::kHil}) {
      if (security_identity(n, w) != identity) continue;
      found = true;
      const Grant g = grant_in(n, w);
      for (const auto& t : g.publish) add_unique(all.publish, t.c_str());
      for (const auto& t : g.subscribe) add_unique(all.subscribe, t.c_str());
    }
    if (found) return all;
  }
  return std::nullopt;
}

}  // namespace hil::node
