// Run events: what a node wants the run log (and the operator) to know, in words. The
// lifecycle is not told this way (lifecycle in node.hpp): events are narration.
#pragma once

#include <cstdint>
#include <string>

#include "hil/node/ports.hpp"
#include "hil/node/topics.hpp"

namespace hil::node {

class Events {
 public:
  Events(Ports& ports, std::string node) : out_(ports.output<topic::RunEvent>()), node_(std::move(node)) {}

  void publish(std::uint64_t sim_time_ns, msg::EventSeverity severity, const std::string& kind, const std::string& text) {
    msg::RunEvent e;
    e.sim_time_ns(sim_time_ns);
    e.seq(seq_++);
    e.node(node_.substr(0, 32));
    e.severity(severity);
    e.kind(kind.substr(0, 32));
    e.text(text.substr(0, 240));
    out_.write(e);
  }
  void info(std::uint64_t t, const std::string& kind, const std::string& text) { publish(t, msg::EVENT_INFO, kind, text); }
  void warn(std::uint64_t t, const std::string& kind, const std::string& text) { publish(t, msg::EVENT_WARNING, kind, text); }
  void error(std::uint64_t t, const std::string& kind, const std::string& text) { publish(t, msg::EVENT_ERROR, kind, text); }

 private:
  Output<topic::RunEvent>& out_;
  std::string node_;
  std::uint32_t seq_ = 0;
};

}  // namespace hil::node
