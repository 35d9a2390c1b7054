#include "hil/postrun/events.hpp"

#include <cstdio>
#include <map>
#include <tuple>

namespace hil::postrun {

std::vector<RunEvent> fold_repeated_events(const std::vector<RunEvent>& events) {
  std::vector<RunEvent> out;
  // (t, node, kind, text) -> index in `out` of the first occurrence.
  std::map<std::tuple<double, std::string, std::string, std::string>, std::size_t> first;
  for (const RunEvent& e : events) {
    const auto [it, inserted] = first.try_emplace(std::make_tuple(e.t_s, e.node, e.kind, e.text), out.size());
    if (inserted) {
      out.push_back(e);
    } else {
      out[it->second].count += e.count;
    }
  }
  return out;
}

std::string event_line(const RunEvent& e) {
  char t[32];
  std::snprintf(t, sizeof t, "%9.3f s  ", e.t_s);
  std::string line = t + e.node + "  " + e.kind + ": " + e.text;
  if (e.count > 1) line += " (x" + std::to_string(e.count) + ")";
  return line;
}

}  // namespace hil::postrun
