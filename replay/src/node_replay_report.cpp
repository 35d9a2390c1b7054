// The node replay's report: the table the CLI prints, node_replay.json and node_replay.html
// (the same figures; node_replay.hpp).
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "hil/postrun/html.hpp"
#include "hil/replay/node_replay.hpp"

namespace hil::replay {

namespace {

// What the stream's samples are called in the headline: "rotor commands", ...
std::string sample_words(const std::string& topic) {
  if (topic == "hil/rotor_command") return "rotor commands";
  if (topic == "hil/controller_status") return "controller status samples";
  if (topic == "hil/run_event") return "run events";
  if (topic == "hil/vehicle_state") return "vehicle states";
  if (topic == "hil/state_measurement") return "state measurements";
  if (topic == "hil/esc_telemetry") return "ESC telemetry samples";
  return topic + " samples";
}

std::string num(double v, int precision = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

// The channel's difference with its unit, e.g. "|delta omega| (rad/s)".
std::string diff_label(const StreamDiff& s) {
  if (s.topic == "hil/rotor_command" || s.topic == "hil/esc_telemetry") return "max |delta omega| (rad/s)";
  return "max |delta| per component";
}

std::string first_text(const StreamDiff& s) {
  std::string t = "seq " + std::to_string(s.first_seq) + ", t = " + num(1e-9 * static_cast<double>(s.first_t_ns), 9) + " s, ";
  if (s.first_channel >= 0 && s.first_channel < static_cast<int>(s.channels.size()))
    t += s.channels[static_cast<std::size_t>(s.first_channel)] + " (" + s.first_field + ")";
  else
    t += s.first_field;
  if (s.first_field != "serialized bytes" && s.first_field != "number of fields")
    t += ": recorded " + num(s.first_recorded, 17) + ", replayed " + num(s.first_replayed, 17) +
         (s.unit.empty() || s.first_channel < 0 ? "" : " " + s.unit);
  return t;
}

std::string count_text(const StreamDiff& s) {
  std::string t =
      std::to_string(s.compared - s.identical) + " of " + std::to_string(s.compared) + " " + sample_words(s.topic) + " differ";
  if (s.missing != 0) t += ", " + std::to_string(s.missing) + " recorded but not replayed";
  if (s.extra != 0) t += ", " + std::to_string(s.extra) + " replayed but not recorded";
  return t;
}

void print_channel_tables(const StreamDiff& s, std::ostream& out) {
  if (s.channels.empty() || s.compared == 0) return;
  char buf[64];
  out << "  " << diff_label(s) << ":\n   ";
  for (const auto& c : s.channels) {
    std::snprintf(buf, sizeof buf, " %13s", c.c_str());
    out << buf;
  }
  out << "\n   ";
  for (double v : s.max_abs) {
    std::snprintf(buf, sizeof buf, " %13.6g", v);
    out << buf;
  }
  out << "\n  divergence over time (" << diff_label(s) << " per " << num(s.bin_s) << " s of simulated time):\n";
  std::snprintf(buf, sizeof buf, "    %-11s", "t (s)");
  out << buf;
  for (const auto& c : s.channels) {
    std::snprintf(buf, sizeof buf, " %13s", c.c_str());
    out << buf;
  }
  out << "\n";
  for (std::size_t b = 0; b < s.bin_max.size(); ++b) {
    const std::string range = num(static_cast<double>(b) * s.bin_s) + "-" + num(static_cast<double>(b + 1) * s.bin_s);
    std::snprintf(buf, sizeof buf, "    %-11s", range.c_str());
    out << buf;
    for (double v : s.bin_max[b]) {
      std::snprintf(buf, sizeof buf, " %13.6g", v);
      out << buf;
    }
    out << "\n";
  }
}

}  // namespace

void print_node_replay(const NodeReplayResult& r, std::ostream& out) {
  out << "node replay: " << r.node << " of " << r.run_log << " (" << config::to_string(r.wiring) << ", "
      << config::to_string(r.time_mode) << "), " << r.inputs_fed << " recorded inputs fed in " << num(r.wall_s, 3) << " s wall\n";
  if (r.compared_until_s >= 0) out << "compared up to t = " << num(r.compared_until_s, 9) << " s (see the notes)\n";
  if (r.streams.empty()) return;
  if (r.streams[0].compared == 0 && !r.diverged()) {
    out << "nothing compared: no recorded " << sample_words(r.streams[0].topic)
        << " the replay could reproduce (see the notes)\n";
  } else if (!r.diverged()) {
    const StreamDiff& h = r.streams[0];
    out << "identical: " << h.compared << " " << sample_words(h.topic);
    for (std::size_t i = 1; i < r.streams.size(); ++i)
      out << ", " << r.streams[i].compared << " " << sample_words(r.streams[i].topic);
    out << "\n";
  } else {
    out << (r.reproducible ? "diverged" : "differs (not reproducible bit for bit, see the notes)") << ":\n";
    for (const StreamDiff& s : r.streams) {
      out << s.topic << ": ";
      if (!s.diverged()) {
        out << "identical (" << s.compared << " " << sample_words(s.topic) << ")\n";
        continue;
      }
      out << count_text(s) << "\n";
      if (s.has_first) out << "  first divergence: " << first_text(s) << "\n";
      print_channel_tables(s, out);
    }
  }
  for (const std::string& n : r.notes) out << "note: " << n << "\n";
}

std::string node_replay_json(const NodeReplayResult& r) {
  nlohmann::json j;
  j["node"] = r.node;
  j["run_log"] = r.run_log;
  j["wiring"] = config::to_string(r.wiring);
  j["time_mode"] = config::to_string(r.time_mode);
  j["identical"] = !r.diverged();
  j["reproducible"] = r.reproducible;
  j["compared_until_s"] = r.compared_until_s < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.compared_until_s);
  j["inputs_fed"] = r.inputs_fed;
  j["wall_s"] = r.wall_s;
  j["notes"] = r.notes;
  for (const StreamDiff& s : r.streams) {
    nlohmann::json t;
    t["topic"] = s.topic;
    t["unit"] = s.unit;
    t["channels"] = s.channels;
    t["recorded"] = s.recorded;
    t["replayed"] = s.replayed;
    t["compared"] = s.compared;
    t["identical"] = s.identical;
    t["missing"] = s.missing;
    t["extra"] = s.extra;
    t["max_abs"] = s.max_abs;
    if (s.has_first) {
      t["first_divergence"] = {{"seq", s.first_seq},           {"t_s", 1e-9 * static_cast<double>(s.first_t_ns)},
                               {"channel", s.first_channel},   {"field", s.first_field},
                               {"recorded", s.first_recorded}, {"replayed", s.first_replayed}};
    } else {
      t["first_divergence"] = nullptr;
    }
    t["bin_s"] = s.bin_s;
    t["bin_max_abs"] = s.bin_max;
    j["streams"].push_back(t);
  }
  return j.dump(2) + "\n";
}

std::string node_replay_html(const NodeReplayResult& r) {
  postrun::HtmlReport h;
  h.title = "Node replay: " + r.node;
  h.verdict = r.diverged() ? "diverged" : "identical";
  h.summary.push_back({"run log", r.run_log});
  h.summary.push_back({"wiring, time", std::string(config::to_string(r.wiring)) + ", " + config::to_string(r.time_mode)});
  h.summary.push_back({"recorded inputs fed", std::to_string(r.inputs_fed)});
  h.summary.push_back({"wall time", num(r.wall_s, 3) + " s"});
  if (r.compared_until_s >= 0) h.summary.push_back({"compared up to", num(r.compared_until_s, 9) + " s"});
  for (const StreamDiff& s : r.streams) {
    h.summary.push_back({s.topic, s.diverged() ? count_text(s) : "identical (" + std::to_string(s.compared) + ")"});
    if (s.has_first) {
      h.summary.push_back({s.topic + ": first divergence", first_text(s)});
      h.marks.push_back({1e-9 * static_cast<double>(s.first_t_ns), "first divergence, " + s.topic, "detection"});
    }
    for (std::size_t c = 0; c < s.channels.size(); ++c)
      h.summary.push_back({s.topic + ": " + s.channels[c] + " " + diff_label(s), num(s.max_abs[c])});
    if (s.channels.empty() || s.compared == 0) continue;
    postrun::Plot p;
    p.title = s.topic + ": |recorded - replayed|";
    p.y_label = s.unit.empty() ? "|delta|" : "|delta| (" + s.unit + ")";
    for (std::size_t c = 0; c < s.channels.size(); ++c) p.series.push_back({s.channels[c], s.t_s, s.abs_diff[c]});
    h.plots.push_back(std::move(p));
  }
  if (r.compared_until_s >= 0) h.marks.push_back({r.compared_until_s, "compared up to here", "info"});
  for (const config::Fault& f : r.faults) h.marks.push_back({f.t_s, std::string("fault: ") + config::to_string(f.kind), "fault"});
  std::sort(h.marks.begin(), h.marks.end(), [](const postrun::Mark& a, const postrun::Mark& b) { return a.t_s < b.t_s; });
  h.events = r.notes;
  return postrun::render_html(h);
}

}  // namespace hil::replay
