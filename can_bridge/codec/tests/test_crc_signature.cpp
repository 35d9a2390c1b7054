// CRC check values, and every data type signature recomputed from the DSDL (the standard way:
// CRC-64-WE over the normalized definition, extended with nested types, crc.hpp). This is how
// the GlobalTimeSync signature and the StatusExtended layout are verified.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "hil/can/crc.hpp"
#include "hil/can/dsdl_types.hpp"

namespace hil::can {
namespace {

std::span<const std::uint8_t> ascii(std::string_view s) { return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}; }

TEST(Crc, CheckValues) {
  EXPECT_EQ(crc16_add(kCrc16Initial, ascii("123456789")), 0x29B1u);  // CRC-16/CCITT-FALSE check
  Crc64We c;
  c.add(std::string_view("123456789"));
  EXPECT_EQ(c.value(), 0x62EC59E3F1A4F00Aull);  // CRC-64/WE check
  // Signature bytes go in least significant first.
  const std::array<std::uint8_t, 8> le{0x1D, 0x95, 0xEC, 0xD7, 0x87, 0x5C, 0x7F, 0x21};
  EXPECT_EQ(crc16_add_signature(kCrc16Initial, RawCommand::kSignature), crc16_add(kCrc16Initial, le));
}

// Normalized definitions written out by hand from the DSDL files.
constexpr std::string_view kStatusExtended =
    "uavcan.equipment.esc.StatusExtended\n"
    "saturated uint7 input_pct\n"
    "saturated uint7 output_pct\n"
    "saturated int9 motor_temperature_degC\n"
    "saturated uint9 motor_angle\n"
    "saturated uint19 status_flags\n"
    "saturated uint5 esc_index";
constexpr std::string_view kGlobalTimeSync =
    "uavcan.protocol.GlobalTimeSync\n"
    "truncated uint56 previous_transmission_timestamp_usec";

static_assert(data_type_signature(kGlobalTimeSync) == GlobalTimeSync::kSignature);
static_assert(data_type_signature(kStatusExtended) == EscStatusExtended::kSignature);

TEST(Signature, HandNormalizedDefinitions) {
  EXPECT_EQ(data_type_signature("uavcan.equipment.esc.RawCommand\nsaturated int14[<=20] cmd"), RawCommand::kSignature);
  EXPECT_EQ(data_type_signature("uavcan.equipment.esc.RPMCommand\nsaturated int18[<=20] rpm"), RPMCommand::kSignature);
  EXPECT_EQ(data_type_signature(kStatusExtended), 0x02DC203C50960EDCull);
  EXPECT_EQ(data_type_signature(kGlobalTimeSync), 0x20271116A793C2DBull);
}

// --- A minimal DSDL v0 normalizer over can_bridge/codec/dsdl/ -----------------------------

#ifndef HIL_DSDL_DIR
#define HIL_DSDL_DIR ""
#endif

struct Dsdl {
  std::filesystem::path root{HIL_DSDL_DIR};
  std::map<std::string, std::uint64_t> cache;

  static std::string trim(std::string s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
  }
  static bool is_primitive(const std::string& base) {
    for (const char* p : {"bool", "uint", "int", "float", "void"}) {
      if (base.rfind(p, 0) == 0 &&
          (base == "bool" || base.find_first_not_of("0123456789", std::strlen(p)) == std::string::npos)) {
        return true;
      }
    }
    return false;
  }
  std::filesystem::path file_of(const std::string& full_name) const {
    const auto dot = full_name.rfind('.');
    std::filesystem::path dir = root;
    std::string ns = full_name.substr(0, dot);
    for (std::size_t p = 0; p != std::string::npos;) {
      const auto q = ns.find('.', p);
      dir /= ns.substr(p, q == std::string::npos ? q : q - p);
      p = q == std::string::npos ? q : q + 1;
    }
    const std::string short_name = full_name.substr(dot + 1);
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      const std::string fn = e.path().filename().string();
      if (fn == short_name + ".uavcan" || (fn.size() > short_name.size() + 8 && fn.ends_with("." + short_name + ".uavcan"))) {
        return e.path();
      }
    }
    return {};
  }
  // Data type signature of `full_name` (e.g. "uavcan.protocol.NodeStatus").
  std::uint64_t signature(const std::string& full_name) {
    if (auto it = cache.find(full_name); it != cache.end()) return it->second;
    const std::string ns = full_name.substr(0, full_name.rfind('.'));
    std::ifstream in(file_of(full_name));
    EXPECT_TRUE(in.good()) << full_name;
    std::string text = full_name;
    std::vector<std::uint64_t> nested;
    for (std::string line; std::getline(in, line);) {
      line = trim(line.substr(0, line.find('#')));
      const auto after_brackets = line.rfind(']') == std::string::npos ? 0 : line.rfind(']');
      if (line.empty() || line.find('=', after_brackets) != std::string::npos) continue;  // constants
      if (line == "---" || line == "@union") {
        text += "\n" + line;
        continue;
      }
      std::istringstream tokens(line);
      std::vector<std::string> t;
      for (std::string w; tokens >> w;) t.push_back(w);
      std::string cast = "saturated";
      if (t[0] == "saturated" || t[0] == "truncated") {
        cast = t[0];
        t.erase(t.begin());
      }
      const std::string base = t[0].substr(0, t[0].find('['));
      const std::string array = t[0].substr(base.size());
      if (base.rfind("void", 0) == 0) {
        text += "\n" + base;
      } else if (is_primitive(base)) {
        text += "\n" + cast + " " + base + array + " " + t[1];
      } else {
        const std::string type = base.find('.') == std::string::npos ? ns + "." + base : base;
        nested.push_back(signature(type));
        text += "\n" + type + array + " " + t[1];
      }
    }
    const std::uint64_t sig = data_type_signature(text, nested);
    cache[full_name] = sig;
    return sig;
  }
};

TEST(Signature, RecomputedFromDsdlFiles) {
  Dsdl dsdl;
  ASSERT_TRUE(std::filesystem::exists(dsdl.root / "uavcan")) << "no DSDL at " << dsdl.root;
  EXPECT_EQ(dsdl.signature("uavcan.equipment.esc.RawCommand"), RawCommand::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.equipment.esc.RPMCommand"), RPMCommand::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.equipment.esc.Status"), EscStatus::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.equipment.esc.StatusExtended"), EscStatusExtended::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.protocol.NodeStatus"), NodeStatus::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.protocol.GlobalTimeSync"), GlobalTimeSync::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.protocol.GetNodeInfo"), GetNodeInfoResponse::kSignature);
  EXPECT_EQ(GetNodeInfoRequest::kSignature, GetNodeInfoResponse::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.protocol.RestartNode"), RestartNodeRequest::kSignature);
  EXPECT_EQ(dsdl.signature("uavcan.protocol.param.GetSet"), ParamGetSetRequest::kSignature);  // nested unions
  EXPECT_EQ(dsdl.signature("uavcan.protocol.param.ExecuteOpcode"), ParamExecuteOpcodeRequest::kSignature);
}

}  // namespace
}  // namespace hil::can
