#include "hil/config/campaign_file.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "controller_yaml.hpp"
#include "fault_yaml.hpp"
#include "hil/config/airframe_file.hpp"
#include "yaml_fields.hpp"

namespace hil::config {

using namespace detail;

CampaignFile load_campaign_file(const std::string& path, const std::string& airframes_dir) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the campaign file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  const Map m(
      root, path, "",
      {"name", "airframes", "losses", "seeds", "wiring", "time_mode", "duration_s", "fault_at_s", "parallel", "stop_opposite",
       "controller"});
  CampaignFile c;
  c.source = path;
  c.name = m.has("name") ? m.text("name") : std::filesystem::path(path).stem().string();
  const YAML::Node a = m.get("airframes");
  if (!a.IsSequence() || a.size() == 0) fail(m.where("airframes"), "expected a list of airframe names or paths");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Where w{path, a[i].Mark(), "airframes[" + std::to_string(i) + "]"};
    if (!a[i].IsScalar()) fail(w, "expected an airframe name or path");
    try {
      const std::string p = resolve_airframe(a[i].as<std::string>(), airframes_dir);
      load_airframe_file(p);
      c.airframes.push_back(p);
    } catch (const ConfigError& e) {
      fail(w, e.what());
    }
  }
  if (m.has("losses")) {
    const std::string l = m.text("losses");
    if (l == "single")
      c.single = true, c.pairs = false;
    else if (l == "pairs")
      c.single = false, c.pairs = true;
    else if (l == "both")
      c.single = true, c.pairs = true;
    else
      fail(m.where("losses"), "expected single, pairs or both, got '" + l + "'");
  }
  if (m.has("seeds")) {
    const YAML::Node s = m.get("seeds");
    if (!s.IsSequence() || s.size() == 0) fail(m.where("seeds"), "expected a list of seeds, e.g. [1, 2, 3]");
    c.seeds.clear();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double v = Map::to_number(s[i], m.where("seeds"));
      require(v >= 0 && v == std::floor(v), m.where("seeds"), "seeds are whole numbers >= 0, got " + fmt(v));
      c.seeds.push_back(static_cast<std::uint64_t>(v));
    }
  }
  if (m.has("wiring")) c.wiring = read_wiring(m, "wiring");
  if (m.has("time_mode")) c.time_mode = read_time_mode(m, "time_mode");
  c.duration_s = m.number_or("duration_s", c.duration_s);
  c.fault_at_s = m.number_or("fault_at_s", c.fault_at_s);
  require(c.duration_s > 0 && c.duration_s <= 3600, m.where("duration_s"), "must be in (0, 3600] s, got " + fmt(c.duration_s));
  require(c.fault_at_s >= 0 && c.fault_at_s < c.duration_s, m.where("fault_at_s"),
          "must be within [0, duration_s), got " + fmt(c.fault_at_s));
  const double p = m.number_or("parallel", c.parallel);
  require(p >= 1 && p <= 64 && p == std::floor(p), m.where("parallel"), "must be a whole number 1-64, got " + fmt(p));
  c.parallel = static_cast<int>(p);
  if (m.has("stop_opposite")) {
    read_stop_opposite(m, "stop_opposite");
    c.stop_opposite = m.text("stop_opposite");
  }
  if (m.has("controller")) c.controller = read_controller(m, "controller");
  return c;
}

}  // namespace hil::config
