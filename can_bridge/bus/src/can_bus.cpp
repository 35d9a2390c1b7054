#include "hil/can/can_bus.hpp"

#include <cstdio>

namespace hil::can {

std::string format_frame(const Frame& frame) {
  char buf[32];
  int n = std::snprintf(buf, sizeof buf, frame.extended ? "%08X#" : "%03X#", static_cast<unsigned>(frame.id));
  const int len = frame.len > 8 ? 8 : frame.len;
  for (int i = 0; i < len && n > 0; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n), "%02X", frame.data[i]);
  }
  return std::string(buf, n > 0 ? static_cast<size_t>(n) : 0);
}

}  // namespace hil::can
