// The field tables (hil/logs/fields.hpp) against their spec, the IDL files: every member of
// every struct named, in IDL order, each sequence as the table's items, and each unit the
// one the member's name carries (names carry units: p_W_m, omega_radps, voltage_V).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hil/logs/fields.hpp"

namespace hil::logs {
namespace {

// The member names of `struct name { ... };` in idl/<file>, in order (comments dropped).
std::vector<std::string> idl_members(const std::string& file, const std::string& name) {
  std::ifstream in(std::string(HIL_SOURCE_DIR) + "/idl/" + file);
  std::stringstream text;
  std::string line;
  while (std::getline(in, line)) text << line.substr(0, line.find("//")) << "\n";
  const std::string s = text.str();
  std::smatch m;
  const std::regex block("struct\\s+" + name + "\\s*\\{([^}]*)\\}");
  if (!std::regex_search(s, m, block)) return {"no struct " + name + " in " + file};
  std::vector<std::string> members;
  const std::string body = m[1];
  const std::regex member("([A-Za-z_][A-Za-z0-9_]*)\\s*(\\[[^\\]]*\\])?\\s*;");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), member); it != std::sregex_iterator(); ++it)
    members.push_back((*it)[1]);
  return members;
}

// The table's fixed fields, with its sequence put where the IDL has it (the tables list the
// sequence apart: the CSV writes its columns last).
template <class Msg>
std::vector<std::string> table_members(const std::vector<std::string>& idl) {
  using T = fields::Table<Msg>;
  std::vector<std::string> names;
  for (const auto& f : T::fields) names.push_back(f.name);
  if constexpr (fields::kHasItems<Msg>) {
    std::size_t at = 0;
    while (at < idl.size() && idl[at] != T::items_name) ++at;
    names.insert(names.begin() + static_cast<std::ptrdiff_t>(std::min(at, names.size())), T::items_name);
  }
  return names;
}

template <class Msg>
void expect_idl_members(const std::string& file, const std::string& name) {
  const std::vector<std::string> idl = idl_members(file, name);
  EXPECT_EQ(table_members<Msg>(idl), idl) << name;
}

template <class Item, std::size_t N>
std::vector<std::string> item_members(const fields::Field<Item> (&f)[N]) {
  std::vector<std::string> names;
  for (const auto& x : f) names.push_back(x.name);
  return names;
}

TEST(FieldTables, NameEveryIdlMemberInIdlOrder) {
  expect_idl_members<msg::VehicleState>("VehicleState.idl", "VehicleState");
  expect_idl_members<msg::StateMeasurement>("StateMeasurement.idl", "StateMeasurement");
  expect_idl_members<msg::ControllerStatus>("ControllerStatus.idl", "ControllerStatus");
  expect_idl_members<msg::RotorCommand>("RotorCommand.idl", "RotorCommand");
  expect_idl_members<msg::EscTelemetry>("EscTelemetry.idl", "EscTelemetry");
  expect_idl_members<msg::NodeState>("NodeState.idl", "NodeState");
  expect_idl_members<msg::RunEvent>("RunEvent.idl", "RunEvent");
  expect_idl_members<msg::CanFrameBatch>("CanFrames.idl", "CanFrameBatch");
  EXPECT_EQ(item_members(fields::Table<msg::EscTelemetry>::item_fields), idl_members("EscTelemetry.idl", "RotorTelemetry"));
  EXPECT_EQ(item_members(fields::Table<msg::CanFrameBatch>::item_fields), idl_members("CanFrames.idl", "CanFrame"));
}

// The unit a name ends in (DESIGN.md: frames and units in names).
std::string unit_of_name(const std::string& name) {
  static const std::vector<std::pair<std::string, std::string>> suffixes = {
      {"_radps", "rad/s"}, {"_mps", "m/s"}, {"_Nm", "N m"}, {"_N", "N"}, {"_m", "m"},
      {"_V", "V"},         {"_A", "A"},     {"_K", "K"},    {"_pct", "%"}};
  for (const auto& [suffix, unit] : suffixes) {
    const auto at = name.rfind(suffix);
    if (at != std::string::npos && (at + suffix.size() == name.size() || name[at + suffix.size()] == '_')) return unit;
  }
  return "";
}

template <class Item, std::size_t N>
void expect_units(const fields::Field<Item> (&f)[N], const std::string& context) {
  for (const auto& x : f) EXPECT_EQ(x.unit, unit_of_name(x.name)) << context << "." << x.name;
}

TEST(FieldTables, UnitsAreTheOnesTheNamesCarry) {
  expect_units(fields::Table<msg::VehicleState>::fields, "VehicleState");
  expect_units(fields::Table<msg::StateMeasurement>::fields, "StateMeasurement");
  expect_units(fields::Table<msg::ControllerStatus>::fields, "ControllerStatus");
  expect_units(fields::Table<msg::RotorCommand>::fields, "RotorCommand");
  expect_units(fields::Table<msg::EscTelemetry>::fields, "EscTelemetry");
  expect_units(fields::Table<msg::EscTelemetry>::item_fields, "RotorTelemetry");
  // The command's element is the speed itself: the sequence's name carries the unit.
  EXPECT_STREQ(fields::Table<msg::RotorCommand>::item_fields[0].unit, "rad/s");
}

TEST(FieldTables, ReadTheMessagesValuesTypedAsTheIdlHasThem) {
  msg::EscTelemetry t;
  t.sim_time_ns(42);
  msg::RotorTelemetry r;
  r.node_id(7);
  r.omega_radps(512.5);
  r.online(true);
  r.voltage_V(15.25f);
  t.rotors({r});
  std::vector<Cell> cells;
  for (const auto& f : fields::Table<msg::EscTelemetry>::item_fields) f.get(t.rotors()[0], cells);
  ASSERT_EQ(cells.size(), 11u);
  EXPECT_EQ(std::get<std::uint64_t>(cells[0]), 7u);      // octet node_id
  EXPECT_EQ(std::get<double>(cells[1]), 512.5);          // double omega_radps
  EXPECT_EQ(std::get<std::uint64_t>(cells[6]), 1u);      // boolean online as 0/1
  EXPECT_EQ(std::get<float>(cells[7]), 15.25f);          // float voltage_V stays a float
  const auto* time = fields::find<msg::EscTelemetry>("sim_time_ns");
  ASSERT_NE(time, nullptr);
  EXPECT_EQ(fields::numbers(*time, t), std::vector<double>{42.0});
  EXPECT_EQ(fields::find<msg::EscTelemetry>("no_such_field"), nullptr);
}

}  // namespace
}  // namespace hil::logs
