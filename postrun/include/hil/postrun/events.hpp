#pragma once
// The event list of a run report: each node's run events in simulated-time order, with
// repeats folded. A node that says the same thing again at the same simulated instant adds
// nothing but a count: before the plant starts, the controller, the CAN bridge and the
// ground station each repeat their "ready" event every 100 ms until they are heard (about 20
// times in a HIL start-up); the report lists each once, with "(x20)". Pure.

#include <string>
#include <vector>

namespace hil::postrun {

struct RunEvent {
  double t_s = 0.0;  // simulated time
  std::string node, kind, text;
  int severity = 0;
  int count = 1;  // how many identical events this entry stands for
};

// Folds every event that repeats an earlier one (same t_s, node, kind and text) into that
// earlier one's count; keeps the order of first occurrences. Events at different times, or
// differing in any field, are never merged.
std::vector<RunEvent> fold_repeated_events(const std::vector<RunEvent>& events);

// "    0.000 s  controller  ready: controller matched the plant (x20)".
std::string event_line(const RunEvent& e);

}  // namespace hil::postrun
