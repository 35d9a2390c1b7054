#include "hil/config/campaign_file.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "controller_yaml.hpp"
#include "fault_yaml.hpp"
#include "hil/config/airframe_file.hpp"
#include "yaml_fields.hpp"

namespace hil::config {

using namespace detail;

namespace {
using CampaignField = Field<CampaignFile>;

// airframes: names or paths, each resolved and loaded (a bad one is named by its entry).
CampaignField airframes_row(const std::string& airframes_dir) {
  return {"airframes", [&airframes_dir](const Map& m, const char* k, CampaignFile& c) {
            const YAML::Node a = m.get(k);
            if (!a.IsSequence() || a.size() == 0) fail(m.where(k), "expected a list of airframe names or paths");
            for (std::size_t i = 0; i < a.size(); ++i) {
              const Where w{m.source(), a[i].Mark(), std::string(k) + "[" + std::to_string(i) + "]"};
              if (!a[i].IsScalar()) fail(w, "expected an airframe name or path");
              try {
                const std::string p = resolve_airframe(a[i].as<std::string>(), airframes_dir);
                load_airframe_file(p);
                c.airframes.push_back(p);
              } catch (const ConfigError& e) {
                fail(w, e.what());
              }
            }
          }};
}

void read_losses(const Map& m, const char* k, CampaignFile& c) {
  if (!m.has(k)) return;
  const std::string l = m.text(k);
  if (l != "single" && l != "pairs" && l != "both") fail(m.where(k), "expected single, pairs or both, got '" + l + "'");
  c.single = l != "pairs";
  c.pairs = l != "single";
}

void read_seeds(const Map& m, const char* k, CampaignFile& c) {
  if (!m.has(k)) return;
  const YAML::Node s = m.get(k);
  if (!s.IsSequence() || s.size() == 0) fail(m.where(k), "expected a list of seeds, e.g. [1, 2, 3]");
  c.seeds.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double v = Map::to_number(s[i], m.where(k));
    require(v >= 0 && whole(v), m.where(k), "seeds are whole numbers >= 0, got " + fmt(v));
    c.seeds.push_back(static_cast<std::uint64_t>(v));
  }
}

// The campaign file's keys (docs/drills.md "Campaign file"), in the order they are read.
std::vector<CampaignField> campaign_fields(const std::string& airframes_dir) {
  using C = CampaignFile;
  return {
      name_or_file_stem("name", &C::name),
      airframes_row(airframes_dir),
      {"losses", read_losses},
      {"seeds", read_seeds},
      choice("wiring", &C::wiring, read_wiring),
      choice("time_mode", &C::time_mode, read_time_mode),
      number("duration_s", &C::duration_s,
             [](double v, const C&) { return unless(v > 0 && v <= 3600, "must be in (0, 3600] s, got " + fmt(v)); }),
      number(
          "fault_at_s", &C::fault_at_s,
          [](double v, const C& c) {
            return unless(v >= 0 && v < c.duration_s, "must be within [0, duration_s), got " + fmt(v));
          },
          IfAbsent::kCheckDefault),
      number("parallel", &C::parallel,
             [](double v, const C&) {
               return unless(v >= 1 && v <= 64 && whole(v), "must be a whole number 1-64, got " + fmt(v));
             }),
      optional_choice("stop_opposite", &C::stop_opposite, read_stop_opposite),
      {"controller", [](const Map& m, const char* k, C& c) { if (m.has(k)) c.controller = read_controller(m, k); }},
  };
}
}  // namespace

CampaignFile load_campaign_file(const std::string& path, const std::string& airframes_dir) {
  const YAML::Node root = load_yaml_file(path, "the campaign file");
  CampaignFile c;
  c.source = path;
  read_fields(root, path, "", campaign_fields(airframes_dir), c);
  return c;
}

}  // namespace hil::config
