// Our codec against the field's reference DroneCAN stack, pydronecan (PyPI `dronecan`, pinned in
// tests/python-requirements.txt; ./hil makes build/pyenv with it): the same transfers, built by
// both, give the same CAN frames (ids and bytes, CRC included), and our receiver decodes
// pydronecan's frames into the values it was given. The service types GetSet, ExecuteOpcode,
// RestartNode and GetNodeInfo are the ones the virtual ESCs answer for any DroneCAN tool.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>

#include "hil/can/codec.hpp"

namespace hil::can {
namespace {

using Frames = std::vector<std::pair<std::uint32_t, std::string>>;  // CAN id, data as hex

// pydronecan's frames for every case of reference_frames.py.
std::map<std::string, Frames> reference_frames() {
  const std::string cmd = std::string(HIL_PYTHON) + " " + HIL_CODEC_TESTS_DIR + "/reference_frames.py";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::map<std::string, Frames> out;
  if (p == nullptr) return out;
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int status = ::pclose(p);
  EXPECT_EQ(status, 0) << cmd << " failed (no pydronecan? ./hil makes build/pyenv with it)";
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    Frames f;
    for (const auto& fr : j["frames"]) f.emplace_back(fr[0].get<std::uint32_t>(), fr[1].get<std::string>());
    out[j["case"].get<std::string>()] = f;
  }
  return out;
}

std::string hex(const Frame& f) {
  std::string s;
  char b[3];
  for (std::size_t i = 0; i < f.len; ++i) {
    std::snprintf(b, sizeof b, "%02x", f.data[i]);
    s += b;
  }
  return s;
}

template <typename T>
Frames ours(const T& msg, std::uint8_t src, std::uint8_t dst, std::uint8_t tid, std::uint8_t prio) {
  TxFrames tx;
  EXPECT_EQ(encode_frames(msg, make_header<T>(prio, src, tid, dst), tx), TxResult::kOk);
  Frames f;
  for (const Frame& fr : tx.view()) f.emplace_back(fr.id & kCanIdMask, hex(fr));
  return f;
}

// pydronecan's frames of one case through our receiver, decoded as T.
template <typename T>
T decoded(const Frames& frames) {
  Receiver rx(0);  // monitor mode: every destination
  rx.add_type<T>();
  Transfer t;
  RxResult r = RxResult::kFrameAccepted;
  for (const auto& [id, data] : frames) {
    Frame f;
    f.id = id;
    f.extended = true;
    f.len = static_cast<std::uint8_t>(data.size() / 2);
    for (std::size_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(std::stoul(data.substr(2 * i, 2), nullptr, 16));
    r = rx.accept(f, 0, t);
  }
  EXPECT_EQ(r, RxResult::kTransferComplete);
  T out{};
  EXPECT_TRUE(decode(t.payload_view(), out));
  return out;
}

ParamValue integer(std::int64_t v) { return ParamValue::integer(v); }
ParamValue real(float v) { return ParamValue::real(v); }
ParamNumericValue numeric_integer(std::int64_t v) { return ParamNumericValue::integer(v); }
ParamNumericValue numeric_real(float v) { return ParamNumericValue::real(v); }
ParamGetSetRequest set_request(const ParamValue& v, std::string_view name) {
  ParamGetSetRequest r;
  r.value = v;
  r.name.set(name);
  return r;
}

class ReferenceStack : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { frames_ = new std::map<std::string, Frames>(reference_frames()); }
  static void TearDownTestSuite() { delete frames_; }
  const Frames& theirs(const std::string& name) {
    EXPECT_TRUE(frames_->count(name)) << name;
    return (*frames_)[name];
  }
  static std::map<std::string, Frames>* frames_;
};
std::map<std::string, Frames>* ReferenceStack::frames_ = nullptr;

TEST_F(ReferenceStack, ParamGetSetRequestsAreTheSameFrames) {
  ParamGetSetRequest by_index;
  by_index.index = 3;
  EXPECT_EQ(ours(by_index, 100, 20, 5, 30), theirs("getset_request_index"));
  EXPECT_EQ(ours(set_request(integer(42), "node_id"), 100, 21, 6, 16), theirs("getset_request_set_integer"));
  EXPECT_EQ(ours(set_request(real(50.0f), "status_rate_hz"), 100, 22, 7, 16), theirs("getset_request_set_real"));
  ParamValue text;
  text.tag = ParamValue::Tag::kString;
  text.string_length = 3;
  text.string_value = {'a', 'b', 'c'};
  EXPECT_EQ(ours(set_request(text, "x"), 100, 22, 8, 16), theirs("getset_request_set_string"));
  ParamValue flag;
  flag.tag = ParamValue::Tag::kBoolean;
  flag.boolean_value = 1;
  EXPECT_EQ(ours(set_request(flag, "b"), 100, 22, 9, 16), theirs("getset_request_set_boolean"));

  const auto r = decoded<ParamGetSetRequest>(theirs("getset_request_set_integer"));
  EXPECT_EQ(r.name.view(), "node_id");
  EXPECT_EQ(r.value.tag, ParamValue::Tag::kInteger);
  EXPECT_EQ(r.value.integer_value, 42);
  const auto s = decoded<ParamGetSetRequest>(theirs("getset_request_set_string"));
  EXPECT_EQ(std::string_view(s.value.string_value.data(), s.value.string_length), "abc");
  EXPECT_EQ(decoded<ParamGetSetRequest>(theirs("getset_request_index")).index, 3);
}

TEST_F(ReferenceStack, ParamGetSetResponsesAreTheSameFrames) {
  ParamGetSetResponse i;
  i.value = i.default_value = integer(20);
  i.max_value = numeric_integer(125);
  i.min_value = numeric_integer(1);
  i.name.set("node_id");
  EXPECT_EQ(ours(i, 20, 100, 5, 30), theirs("getset_response_integer"));
  ParamGetSetResponse f;
  f.value = f.default_value = real(100.0f);
  f.max_value = numeric_real(500.0f);
  f.min_value = numeric_real(1.0f);
  f.name.set("status_rate_hz");
  EXPECT_EQ(ours(f, 23, 100, 31, 16), theirs("getset_response_real"));
  EXPECT_EQ(ours(ParamGetSetResponse{}, 20, 100, 0, 30), theirs("getset_response_empty"));

  const auto d = decoded<ParamGetSetResponse>(theirs("getset_response_real"));
  EXPECT_EQ(d.name.view(), "status_rate_hz");
  EXPECT_EQ(d.value.real_value, 100.0f);
  EXPECT_EQ(d.max_value.tag, ParamNumericValue::Tag::kReal);
  EXPECT_EQ(d.max_value.real_value, 500.0f);
  EXPECT_EQ(decoded<ParamGetSetResponse>(theirs("getset_response_integer")).min_value.integer_value, 1);
}

TEST_F(ReferenceStack, ExecuteOpcodeRestartNodeAndNodeInfoAreTheSameFrames) {
  EXPECT_EQ(ours(ParamExecuteOpcodeRequest{}, 100, 20, 1, 16), theirs("opcode_request_save"));
  EXPECT_EQ(ours(ParamExecuteOpcodeResponse{-5, false}, 20, 100, 1, 16), theirs("opcode_response_failed"));
  EXPECT_EQ(ours(ParamExecuteOpcodeResponse{0, true}, 20, 100, 2, 16), theirs("opcode_response_ok"));
  EXPECT_EQ(decoded<ParamExecuteOpcodeResponse>(theirs("opcode_response_failed")).argument, -5);
  EXPECT_EQ(ours(RestartNodeRequest{RestartNodeRequest::kMagicNumber}, 100, 25, 3, 16), theirs("restart_request"));
  EXPECT_EQ(decoded<RestartNodeRequest>(theirs("restart_request")).magic_number, RestartNodeRequest::kMagicNumber);
  EXPECT_EQ(ours(RestartNodeResponse{true}, 25, 100, 3, 16), theirs("restart_response"));

  GetNodeInfoResponse info;
  info.status.uptime_sec = 7;
  info.status.mode = NodeStatus::kModeInitialization;
  info.software_version.minor = 1;
  info.hardware_version.major = 1;
  for (std::size_t k = 0; k < 16; ++k) info.hardware_version.unique_id[k] = static_cast<std::uint8_t>(0x10 + k);
  info.set_name("org.hil.virtual_esc");
  EXPECT_EQ(ours(info, 20, 100, 4, 30), theirs("node_info_response"));
  const auto d = decoded<GetNodeInfoResponse>(theirs("node_info_response"));
  EXPECT_EQ(d.name_view(), "org.hil.virtual_esc");
  EXPECT_EQ(d.hardware_version.unique_id, info.hardware_version.unique_id);
}

}  // namespace
}  // namespace hil::can
