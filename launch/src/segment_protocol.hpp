// The CAN segment's agent protocol (segment_agent.cpp states the messages): one text line
// per message, fields separated by tabs (no field holds a tab or a newline).
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace hil::launch {

inline std::vector<std::string> protocol_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, '\t');) fields.push_back(f);
  return fields;
}

}  // namespace hil::launch
