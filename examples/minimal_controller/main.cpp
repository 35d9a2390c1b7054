// minimal_controller: the smallest controller that takes part in a hil run (docs/controller.md).
//
// A PD hover of the Tilt-Hex (airframes/tilt-hex.yaml) with a fixed allocation: the wrench
// [R^T f_W; tau_B] is mapped to u = w^2 by the inverse of the 6x6 matrix [F1; F2] of the six
// rotors, computed once. It answers every state measurement with one rotor command, shows
// its lifecycle on hil/node_state and ends when the plant has ended. It does no fault
// handling: it neither reads the ESC failure flags nor publishes hil/controller_status, so a
// drill grades its detection "not reported".
//
// Uses only Fast DDS and the types fastddsgen makes from the testbed's idl/.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;
constexpr int kRotors = 6;
constexpr double kPi = 3.14159265358979323846;

volatile std::sig_atomic_t g_stop = 0;

// The Tilt-Hex (airframes/tilt-hex.yaml): seed 000's (35, 25, 0) deg hexarotor.
constexpr double kMass_kg = 1.8, kGravity_mps2 = 9.81, kArm_m = 0.3726;
constexpr double kAlpha_rad = 35 * kPi / 180, kBeta_rad = 25 * kPi / 180;
constexpr double kCf_Ns2 = 2.50821e-5, kCtau_Nms2 = 4.80263e-7;
constexpr double kMinSpeed_radps = 100.53, kMaxSpeed_radps = 691.69;
constexpr Vec3 kInertia_kgm2 = {1.1549e-2, 1.1368e-2, 1.9444e-2};

std::string env(const char* name, const std::string& fallback = "") {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The allocation: column i of [F1; F2] (seed 000 eqs. 31-33, 7), rotor 1 CW, spins alternating.
using Mat6 = std::array<std::array<double, kRotors>, kRotors>;
Mat6 allocation_matrix() {
  Mat6 F{};
  for (int i = 0; i < kRotors; ++i) {
    const double theta = i * kPi / 3, a = (i % 2 == 0 ? 1 : -1) * kAlpha_rad;
    const Vec3 v = {std::sin(kBeta_rad), -std::sin(a) * std::cos(kBeta_rad), std::cos(a) * std::cos(kBeta_rad)};  // Rx(a) Ry(b) e3
    const Vec3 z = {std::cos(theta) * v[0] - std::sin(theta) * v[1], std::sin(theta) * v[0] + std::cos(theta) * v[1], v[2]};
    const Vec3 p = {kArm_m * std::cos(theta), kArm_m * std::sin(theta), 0.0};
    const double k = i % 2 == 0 ? -1.0 : 1.0;  // +1 CCW, -1 CW
    const Vec3 m = cross(p, z);
    for (int r = 0; r < 3; ++r) {
      F[r][i] = kCf_Ns2 * z[r];
      F[3 + r][i] = kCf_Ns2 * m[r] - k * kCtau_Nms2 * z[r];
    }
  }
  return F;
}

// The inverse by Gauss-Jordan elimination with partial pivoting (once, at start).
Mat6 inverse(Mat6 a) {
  Mat6 inv{};
  for (int i = 0; i < kRotors; ++i) inv[i][i] = 1.0;
  for (int c = 0; c < kRotors; ++c) {
    int pivot = c;
    for (int r = c + 1; r < kRotors; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[pivot][c])) pivot = r;
    }
    std::swap(a[c], a[pivot]);
    std::swap(inv[c], inv[pivot]);
    const double d = a[c][c];
    for (int k = 0; k < kRotors; ++k) a[c][k] /= d, inv[c][k] /= d;
    for (int r = 0; r < kRotors; ++r) {
      if (r == c) continue;
      const double f = a[r][c];
      for (int k = 0; k < kRotors; ++k) a[r][k] -= f * a[c][k], inv[r][k] -= f * inv[c][k];
    }
  }
  return inv;
}

// The hover reference: p_ref_W_m of the run configuration (a YAML line "p_ref_W_m: [x, y, z]").
Vec3 reference_from(const std::string& run_config) {
  std::ifstream in(run_config);
  for (std::string line; std::getline(in, line);) {
    Vec3 p{};
    if (std::sscanf(line.c_str(), "p_ref_W_m: [%lf, %lf, %lf]", &p[0], &p[1], &p[2]) == 3) return p;
  }
  std::cerr << "minimal_controller: no p_ref_W_m in " << run_config << ", holding [0, 0, 1]\n";
  return {0, 0, 1};
}

// The PD law: a force in W and a moment in B, mapped to the rotors by the fixed inverse.
class HoverLaw {
 public:
  explicit HoverLaw(const Vec3& p_ref) : p_ref_(p_ref), inv_(inverse(allocation_matrix())) {}

  void command(const hil::msg::StateMeasurement& m, std::vector<double>& omega) const {
    Mat3 R = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    Vec3 f_W = {0, 0, kMass_kg * kGravity_mps2}, tau{};
    if (m.valid()) {
      const auto& q = m.q_WB();  // (w, x, y, z)
      const double w = q[0], x = q[1], y = q[2], z = q[3];
      R = {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
      // e_R = 1/2 vee(R_d^T R - R^T R_d) with R_d = I (level, heading 0).
      const Vec3 e_R = {0.5 * (R[2][1] - R[1][2]), 0.5 * (R[0][2] - R[2][0]), 0.5 * (R[1][0] - R[0][1])};
      for (int k = 0; k < 3; ++k) {
        f_W[k] += kMass_kg * (-kKp * (m.p_W_m()[k] - p_ref_[k]) - kKd * m.v_W_mps()[k]);
        tau[k] = kInertia_kgm2[k] * (-kKR * e_R[k] - kKw * m.omega_B_radps()[k]);
      }
    }
    std::array<double, kRotors> wrench{};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) wrench[r] += R[k][r] * f_W[k];  // R^T f_W
      wrench[3 + r] = tau[r];
    }
    for (int i = 0; i < kRotors; ++i) {
      double u = 0.0;
      for (int k = 0; k < kRotors; ++k) u += inv_[i][k] * wrench[k];
      const double lo = kMinSpeed_radps * kMinSpeed_radps, hi = kMaxSpeed_radps * kMaxSpeed_radps;
      omega[static_cast<size_t>(i)] = std::sqrt(std::min(std::max(u, lo), hi));
    }
  }

 private:
  // Position: natural frequency 2 rad/s, damping 0.75; attitude: 6 rad/s, 0.8 (per unit inertia).
  static constexpr double kKp = 4.0, kKd = 3.0, kKR = 36.0, kKw = 9.6;
  Vec3 p_ref_;
  Mat6 inv_;
};

}  // namespace

int run_controller();

int main() {
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::signal(SIGINT, [](int) { g_stop = 1; });
  return run_controller();
}

namespace {

// The QoS docs/controller.md asks for: reliable everywhere, the node state TRANSIENT_LOCAL,
// and in real-time runs a liveliness lease of at most 1 s on the writers.
dds::DataWriterQos writer_qos(bool state, bool realtime) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = state ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = state ? dds::KEEP_LAST_HISTORY_QOS : dds::KEEP_ALL_HISTORY_QOS;
  q.history().depth = 1;
  if (realtime) {
    q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(1, 0);
    q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 250000000);
  }
  return q;
}

dds::DataReaderQos reader_qos(bool state) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = state ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  return q;
}

// DDS Security with the files the launcher names (a --secure run).
void add_security(dds::DomainParticipantQos& qos) {
  const std::string dir = env("HIL_SECURITY_DIR");
  if (dir.empty()) return;
  const std::string id = env("HIL_SECURITY_IDENTITY", "controller");
  auto& p = qos.properties().properties();
  const auto file = [&](const std::string& name) { return "file://" + dir + "/" + name; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca.cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(id + ".cert.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", file("crl.pem"));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(id + ".key.pem"));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca.cert.pem"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(id + ".permissions.p7s"));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// The participant and its endpoints: one per topic the wiring table gives a controller.
struct Endpoints {
  dds::DomainParticipant* participant = nullptr;
  dds::DataReader *measurement = nullptr, *telemetry = nullptr, *state_in = nullptr;
  dds::DataWriter *command = nullptr, *status = nullptr, *event = nullptr, *state_out = nullptr;

  template <class PubSub>
  dds::Topic* topic(const char* name) {
    dds::TypeSupport type(new PubSub());
    type.register_type(participant);
    return participant->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }

  bool create(bool realtime) {
    // The profile the launcher names (FASTRTPS_DEFAULT_PROFILES_FILE: loopback only, or the run's
    // host-side profile in HIL): loaded before the default QoS is read, or its transports would
    // not apply (Fast DDS reads the file by itself only at the first create_participant).
    dds::DomainParticipantFactory::get_instance()->load_profiles();
    dds::DomainParticipantQos qos = dds::DomainParticipantFactory::get_instance()->get_default_participant_qos();
    qos.name(env("HIL_NODE_NAME", "controller"));  // the wiring table's owner of hil/rotor_command
    if (const std::string id = env("HIL_DDS_PARTICIPANT_ID"); !id.empty()) qos.wire_protocol().participant_id = std::stoi(id);
    add_security(qos);
    participant = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(std::stoi(env("HIL_DDS_DOMAIN", "0"))), qos);
    if (participant == nullptr) return false;
    dds::Subscriber* sub = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    dds::Publisher* pub = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    measurement = sub->create_datareader(topic<hil::msg::StateMeasurementPubSubType>("hil/state_measurement"), reader_qos(false));
    telemetry = sub->create_datareader(topic<hil::msg::EscTelemetryPubSubType>("hil/esc_telemetry"), reader_qos(false));
    dds::Topic* node_state = topic<hil::msg::NodeStatePubSubType>("hil/node_state");  // one topic, read and written
    state_in = sub->create_datareader(node_state, reader_qos(true));
    command = pub->create_datawriter(topic<hil::msg::RotorCommandPubSubType>("hil/rotor_command"), writer_qos(false, realtime));
    status = pub->create_datawriter(topic<hil::msg::ControllerStatusPubSubType>("hil/controller_status"), writer_qos(false, realtime));
    event = pub->create_datawriter(topic<hil::msg::RunEventPubSubType>("hil/run_event"), writer_qos(false, realtime));
    state_out = pub->create_datawriter(node_state, writer_qos(true, realtime));
    return measurement && telemetry && state_in && command && status && event && state_out;
  }

  ~Endpoints() {
    if (participant == nullptr) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

int matched(dds::DataWriter* w) {
  dds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}
int matched(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

void publish_state(Endpoints& e, hil::msg::LifecycleState s, uint64_t sim_time_ns, uint32_t& seq) {
  hil::msg::NodeState m;
  m.sim_time_ns(sim_time_ns);
  m.seq(seq++);
  m.node("controller");
  m.state(s);
  e.state_out->write(&m);
}

// Ready once every peer of the wiring table matched: the plant's measurement, the ESC
// telemetry, and the readers of the command (plant or bridge, and the ground station).
bool await_peers(Endpoints& e) {
  const int recorder = env("HIL_RECORDER", "1") == "1" ? 1 : 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    if (matched(e.measurement) >= 1 && matched(e.telemetry) >= 1 && matched(e.command) >= 1 + recorder &&
        matched(e.status) >= recorder && matched(e.event) >= recorder)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Whether the plant (the run's clock) has ended; drains the other node states.
bool plant_ended(Endpoints& e) {
  hil::msg::NodeState s;
  dds::SampleInfo info;
  bool ended = false;
  while (e.state_in->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (info.valid_data && s.node() == "plant")
      ended = s.state() == hil::msg::NODE_ENDED || s.state() == hil::msg::NODE_ABORTED;
  }
  return ended;
}

// Answers each measurement once, with its seq and sim_time_ns, until the plant has ended.
void control_loop(Endpoints& e, const HoverLaw& law, uint32_t& state_seq) {
  hil::msg::StateMeasurement m;
  hil::msg::EscTelemetry tel;
  hil::msg::RotorCommand cmd;
  cmd.omega_cmd_radps().resize(kRotors);
  cmd.controller_mode(hil::msg::CONTROLLER_MODE_NOMINAL);
  dds::SampleInfo info;
  bool answered = false, running = false;
  uint32_t last_seq = 0;
  const auto ok = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  while (!g_stop && !plant_ended(e)) {
    e.measurement->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
    while (e.telemetry->take_next_sample(&tel, &info) == ok) {
    }  // not used: no fault handling
    while (e.measurement->take_next_sample(&m, &info) == ok) {
      if (!info.valid_data || (answered && m.seq() == last_seq)) continue;  // a re-sent measurement: answered once
      answered = true;
      last_seq = m.seq();
      law.command(m, cmd.omega_cmd_radps());
      cmd.sim_time_ns(m.sim_time_ns());
      cmd.seq(m.seq());
      e.command->write(&cmd);
      if (!running) {
        publish_state(e, hil::msg::NODE_RUNNING, m.sim_time_ns(), state_seq);
        running = true;
      }
    }
  }
}

}  // namespace

int run_controller() {
  const bool realtime = env("HIL_TIME_MODE") == "realtime";
  Endpoints e;
  if (!e.create(realtime)) {
    std::cerr << "minimal_controller: cannot create the DDS participant or its endpoints (domain " << env("HIL_DDS_DOMAIN", "0")
              << ")\n";
    return 2;
  }
  const HoverLaw law(reference_from(env("HIL_RUN_CONFIG")));
  uint32_t state_seq = 0;
  publish_state(e, hil::msg::NODE_CONFIGURING, 0, state_seq);
  if (!await_peers(e)) {
    publish_state(e, hil::msg::NODE_ABORTED, 0, state_seq);
    std::cerr << "minimal_controller: the run's peers did not match\n";
    return 3;
  }
  publish_state(e, hil::msg::NODE_READY, 0, state_seq);
  std::cout << "minimal_controller: ready" << std::endl;
  control_loop(e, law, state_seq);
  publish_state(e, hil::msg::NODE_ENDED, 0, state_seq);
  for (auto* w : {e.command, e.state_out}) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  std::cout << "minimal_controller: ended" << std::endl;
  return 0;
}
