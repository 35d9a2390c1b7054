// CSV decoders of the hil DDS topic types (idl/): the columns and cells of a type come from
// its field table (hil/logs/fields.hpp): the fixed fields in IDL order (vectors as _x/_y/_z,
// quaternions as _w/_x/_y/_z), then n_<item>s and the fields of each element of the per-rotor
// (per-frame) sequence as groups rotor<i>_<field>. To add a type: a Table in fields.hpp and
// one line in kDecoders. Samples whose sequences exceed the IDL bound are malformed: decode fails.
#include "hil/logs/decoders.hpp"

#include <charconv>
#include <string>

#include "CanFramesPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/fields.hpp"

namespace hil::logs {

namespace {

using Columns = std::vector<std::string>;

void add_names(Columns& c, const std::string& name, fields::Shape shape) {
  switch (shape) {
    case fields::Shape::kScalar:
      c.push_back(name);
      return;
    case fields::Shape::kXyz:
      for (const char* axis : {"_x", "_y", "_z"}) c.push_back(name + axis);
      return;
    case fields::Shape::kWxyz:
      for (const char* axis : {"_w", "_x", "_y", "_z"}) c.push_back(name + axis);
      return;
  }
}

template <class Msg>
Columns columns(std::size_t width) {
  using T = fields::Table<Msg>;
  Columns c;
  for (const auto& f : T::fields) add_names(c, f.name, f.shape);
  if constexpr (fields::kHasItems<Msg>) {
    c.push_back(std::string("n_") + T::item_noun + "s");
    for (std::size_t i = 0; i < width; ++i) {
      const std::string prefix = T::item_noun + std::to_string(i) + "_";
      for (const auto& f : T::item_fields) add_names(c, prefix + (*f.name != '\0' ? f.name : T::items_name), f.shape);
    }
  }
  return c;
}

template <class Msg, class PubSub>
bool decode(std::span<const std::uint8_t> sample, DecodedRow& row) {
  using T = fields::Table<Msg>;
  thread_local PubSub type;  // stateless in deserialize: reuse
  Msg m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells.clear();
  for (const auto& f : T::fields) f.get(m, row.cells);
  if constexpr (fields::kHasItems<Msg>) {
    const auto& items = T::items(m);
    if (items.size() > T::max_items) return false;
    row.cells.emplace_back(std::uint64_t{items.size()});
    for (const auto& item : items) {
      for (const auto& f : T::item_fields) f.get(item, row.cells);
    }
    row.width = items.size();
  }
  return true;
}

template <class Msg, class PubSub>
constexpr Decoder decoder() {
  return {fields::Table<Msg>::type_name, columns<Msg>, decode<Msg, PubSub>};
}

constexpr Decoder kDecoders[] = {
    decoder<msg::StateMeasurement, msg::StateMeasurementPubSubType>(),
    decoder<msg::ControllerStatus, msg::ControllerStatusPubSubType>(),
    decoder<msg::VehicleState, msg::VehicleStatePubSubType>(),
    decoder<msg::RotorCommand, msg::RotorCommandPubSubType>(),
    decoder<msg::EscTelemetry, msg::EscTelemetryPubSubType>(),
    decoder<msg::NodeState, msg::NodeStatePubSubType>(),
    decoder<msg::RunEvent, msg::RunEventPubSubType>(),
    decoder<msg::CanFrameBatch, msg::CanFrameBatchPubSubType>(),
};

}  // namespace

const Decoder* find_decoder(std::string_view type_name) {
  for (const Decoder& d : kDecoders) {
    if (type_name == d.type_name) return &d;
  }
  return nullptr;
}

std::vector<std::string> decoder_type_names() {
  std::vector<std::string> names;
  for (const Decoder& d : kDecoders) names.emplace_back(d.type_name);
  return names;
}

// Shortest text that parses back to the same value (std::to_chars): exact and compact.
template <typename T>
std::string shortest(T value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

std::string format_cell(const Cell& cell) {
  if (const auto* d = std::get_if<double>(&cell)) return shortest(*d);
  if (const auto* f = std::get_if<float>(&cell)) return shortest(*f);
  if (const auto* i = std::get_if<std::int64_t>(&cell)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&cell)) return std::to_string(*u);
  if (const auto* s = std::get_if<std::string>(&cell)) return *s;
  return "";
}

}  // namespace hil::logs
