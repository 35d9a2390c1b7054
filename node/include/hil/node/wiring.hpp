// Who publishes and who takes each topic, for each mode of a run: one table (wiring.cpp),
// not `if (hil)` branches and peer-count arithmetic in the nodes. Lockstep and real time
// share the table (they differ in how long a node waits, not in who talks to whom).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::node {

// The run's DDS participants (the virtual ESCs are on CAN and the motor wiring only).
enum class NodeName : std::uint8_t { kPlant, kController, kCanBridge, kGroundStation };
inline constexpr int kNodeNames = 4;
const char* to_string(NodeName n);  // "plant", "controller", "can_bridge", "ground_station"
std::optional<NodeName> node_named(const std::string& name);  // nullopt: not a DDS node (e.g. "esc3")

using NodeSet = std::uint8_t;  // bit k: NodeName k
inline constexpr NodeSet bit(NodeName n) { return static_cast<NodeSet>(1u << static_cast<unsigned>(n)); }

struct Route {
  const char* topic;
  NodeSet publishers;
  NodeSet takers;
};

class Wiring {
 public:
  // The table of a run: SIL or HIL, with or without the ground station. A replay (the
  // ground station recording `hil replay`): it takes the run's topics from whoever plays
  // them, waiting for no publisher (a play may hold only some topics). HIL with rotors on
  // telemetry (RunConfig::unwired_rotors): the plant takes the controller's commands too (its
  // motor model of an unwired rotor runs on them between the ESC's reports).
  static Wiring of(config::Wiring wiring, bool ground_station, bool replay = false, bool rotors_on_telemetry = false);
  static Wiring of(const config::RunConfig& rc) {
    return of(rc.wiring, rc.ground_station, rc.replay, rc.any_on_telemetry());
  }

  const std::vector<Route>& routes() const { return routes_; }
  NodeSet nodes() const { return nodes_; }  // every participant of the run
  bool has(NodeName n) const { return (nodes_ & bit(n)) != 0; }
  bool publishes(NodeName n, const char* topic) const;
  bool takes(NodeName n, const char* topic) const;
  int publishers(const char* topic) const;
  int takers(const char* topic) const;

 private:
  std::vector<Route> routes_;
  NodeSet nodes_ = 0;
};

// "controller, ground_station": the names in a set, for messages.
std::string names(NodeSet s);

// The DDS Security identity (docs/security.md) node `n` joins a run of wiring `w` as: its
// name, or NAME-sil / NAME-hil for a node that publishes other topics in SIL than in HIL
// (the plant: in SIL it runs the motor models and publishes their ESC telemetry, in HIL only
// the bridge does). "" when `n` is not in such a run.
std::string security_identity(NodeName n, config::Wiring w);
// What an identity may publish and subscribe: the topics the wiring table gives the node
// as it (in live runs and replays, recorded or not).
struct Grant {
  std::vector<std::string> publish, subscribe;
};
std::optional<Grant> grant_of_identity(const std::string& identity);  // nullopt: not a node's
// Every node identity of security_identity().
std::vector<std::string> node_identities();

}  // namespace hil::node
