// A CanBus as something a node (node/) waits on: the step of a node that talks CAN says
// "wake me when a frame can be received, at most this long" (header only: the node
// framework is the user's dependency, not the bus library's).
#pragma once

#include <algorithm>
#include <chrono>

#include "hil/can/can_bus.hpp"
#include "hil/node/ports.hpp"

namespace hil::can {

class CanReadable final : public node::Waitable {
 public:
  explicit CanReadable(CanBus& bus) : bus_(bus) {}
  bool wait(std::chrono::nanoseconds timeout) override {
    // Round up: a wait of 0.3 ms must not become a busy poll of 0 ms.
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(timeout).count();
    return bus_.wait_readable(static_cast<int>(std::clamp<long long>(ms, 0, 1000)));
  }

 private:
  CanBus& bus_;
};

}  // namespace hil::can
