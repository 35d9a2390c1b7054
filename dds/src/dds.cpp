#include "hil/dds/dds.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <mutex>
#include <type_traits>

namespace hil::dds {

std::string shipped_profile_path() {
  if (const char* home = std::getenv("HIL_HOME"); home != nullptr && *home != '\0') {
    return (std::filesystem::path(home) / "dds" / "loopback_profile.xml").string();
  }
  return HIL_DDS_PROFILE;
}

Duration to_duration(std::chrono::nanoseconds d) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(d);
  return Duration(static_cast<int32_t>(s.count()), static_cast<uint32_t>((d - s).count()));
}

namespace {

// Loads the shipped profile once per process unless the user brings their own.
const char* participant_profile() {
  static std::once_flag once;
  static bool loaded = false;
  const char* user = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (user != nullptr && *user != '\0') {
    // Fast DDS reads it on its first create_participant, after the QoS were copied from the
    // factory's default: load it now, or the user's transports would not apply.
    std::call_once(once, [] { fdds::DomainParticipantFactory::get_instance()->load_profiles(); });
    return nullptr;
  }
  std::call_once(once, [] {
    const std::string path = shipped_profile_path();
    loaded = fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) == ReturnCode::RETCODE_OK;
    if (!loaded) throw Error("cannot load the DDS profile " + path);
  });
  return "hil_loopback";
}

}  // namespace

void DiscoveredWriters::participant(const std::string& prefix, const std::string& name, bool gone) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (gone) {
    names_.erase(prefix);
    std::erase_if(writers_, [&](const auto& w) { return w.second.first == prefix; });
  } else {
    names_[prefix] = name;
  }
  changes_.fetch_add(1, std::memory_order_relaxed);
}

void DiscoveredWriters::writer(const std::string& guid, const std::string& prefix, const std::string& topic, bool gone) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (gone) {
    writers_.erase(guid);
  } else {
    writers_[guid] = {prefix, topic};
  }
  changes_.fetch_add(1, std::memory_order_relaxed);
}

std::vector<RemoteWriter> DiscoveredWriters::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RemoteWriter> out;
  for (const auto& [guid, w] : writers_) {
    const auto name = names_.find(w.first);
    out.push_back({w.second, name != names_.end() ? name->second : "", w.first});
  }
  return out;
}

namespace {
std::string prefix_text(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
  std::string s;
  char b[4];
  for (unsigned i = 0; i < p.size; ++i) {
    std::snprintf(b, sizeof b, i ? ".%02x" : "%02x", p.value[i]);
    s += b;
  }
  return s;
}
}  // namespace

// Discovery's callbacks (Fast DDS's threads): what the node framework checks for intruders.
// Registered with no status mask, so the entities' own statuses stay with them.
class Participant::Listener final : public fdds::DomainParticipantListener {
 public:
  explicit Listener(DiscoveredWriters& d) : d_(d) {}
  void on_participant_discovery(fdds::DomainParticipant* self, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const auto& prefix = info.info.m_guid.guidPrefix;
    if (prefix == self->guid().guidPrefix) return;
    const bool gone = info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT;
    d_.participant(prefix_text(prefix), info.info.m_participantName.to_string(), gone);
  }
  void on_publisher_discovery(fdds::DomainParticipant* self, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    const auto& guid = info.info.guid();
    if (guid.guidPrefix == self->guid().guidPrefix) return;
    const bool gone = info.status == S::REMOVED_WRITER;
    std::ostringstream id;
    id << guid;
    d_.writer(id.str(), prefix_text(guid.guidPrefix), info.info.topicName().to_string(), gone);
  }

 private:
  DiscoveredWriters& d_;
};

namespace {
[[maybe_unused]] const int kThreadIdCache = keep_thread_id_cache();
}  // namespace

Participant::Participant(uint32_t domain_id, const std::string& node_name, std::chrono::nanoseconds announcement_period,
                         const std::optional<SecurityFiles>& security, Pace pace)
    : domain_id_(domain_id), node_name_(node_name), pace_(pace), permissions_(security ? security->permissions : ""), listener_(std::make_unique<Listener>(discovered_)) {
  if (domain_id > 232) throw Error("DDS domain id " + std::to_string(domain_id) + " is out of range (0-232)");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const char* profile = participant_profile();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();  // a user's file's default
  if (profile != nullptr) factory->get_participant_qos_from_profile(profile, qos);
  qos.name(node_name);
  if (announcement_period > std::chrono::nanoseconds::zero()) {
    qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = to_duration(announcement_period);
  }
  if (const char* id = std::getenv("HIL_DDS_PARTICIPANT_ID"); id != nullptr && *id != '\0') {
    const int n = std::atoi(id);
    if (n < 0 || n >= kMaxParticipantId) throw Error("HIL_DDS_PARTICIPANT_ID=" + std::string(id) + ": must be 0-31");
    qos.wire_protocol().participant_id = n;
  }
  if (security) {
    check_security_files(*security);
    add_security_properties(*security, qos.properties());
  }
  participant_ = factory->create_participant(domain_id, qos, listener_.get(), fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw Error("cannot create the DDS participant '" + node_name + "' on domain " + std::to_string(domain_id));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) throw Error("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

fdds::Topic* Participant::topic(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  type.register_type(participant_);
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw Error("cannot create DDS topic '" + name + "'");
  topics_[name] = t;
  return t;
}

namespace {
// Data-sharing delivery (the reader maps the writer's history, no message at all) is off:
// the shared-memory transport was faster here (a lockstep SIL hover with the recorder, 30 s
// simulated: 4.2 s wall against 5.3 s with data sharing); DDS Security cannot protect it;
// inside the vcan sandbox /dev/shm is the sandbox's own (the sandbox shares the host's files,
// /etc/machine-id too, so a host peer would take it for the same machine); and a capture of
// the traffic (UDP only) sees every sample. (A node restarted after a SIGKILL needs a
// participant id of its own then: see Participant.)
template <class Qos>
void no_data_sharing(Qos& q) {
  q.data_sharing().off();
}

// History and resources are the same policy types for writers and readers.
template <class Qos>
void set_history(Qos& q, Delivery d) {
  if (d == Delivery::kEverySample || (d == Delivery::kState && std::is_same_v<Qos, fdds::DataReaderQos>)) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 8192;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = 8192;
  } else {
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
  }
}
}  // namespace

// The endpoint liveliness of a real-time run: a peer that stops asserting it for 1 s is
// not alive (e.g. SIGKILLed). Lockstep runs leave it AUTOMATIC with an infinite lease (the
// default): with a finite one, every sample received re-arms the reader's liveliness timer,
// one more wake-up of the event thread per sample (lockstep SIL with the recorder: 10.9x ->
// 12.4x real time).
template <class Qos>
void set_liveliness(Qos& q, Pace pace) {
  if (pace == Pace::kLockstep) return;
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = to_duration(std::chrono::seconds(1));
  if constexpr (std::is_same_v<Qos, fdds::DataWriterQos>) q.liveliness().announcement_period = to_duration(std::chrono::milliseconds(250));
}

fdds::DataWriterQos writer_qos(Delivery d, Pace pace) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = to_duration(std::chrono::milliseconds(50));
  q.durability().kind = d == Delivery::kState ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  // A sample that reached a reader before the reader matched this writer is repaired on
  // the next heartbeat: make that 50 ms, not the default 3 s.
  q.reliable_writer_qos().times.heartbeatPeriod = to_duration(std::chrono::milliseconds(50));
  set_liveliness(q, pace);
  // Lockstep: after each sample sent, Fast DDS ignores the readers' NACKs for it this long,
  // by a timer on the participant's event thread. Its default (0) wakes that thread for
  // every sample written; 5 ms, once per 5 ms (8.5x -> 10.9x), and a lost sample is still
  // repaired once the loop pauses for it.
  if (pace == Pace::kLockstep) q.reliable_writer_qos().times.nackSupressionDuration = to_duration(std::chrono::milliseconds(5));
  set_history(q, d);
  no_data_sharing(q);
  return q;
}

fdds::DataReaderQos reader_qos(Delivery d, Pace pace) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = d == Delivery::kState ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  set_liveliness(q, pace);
  set_history(q, d);
  no_data_sharing(q);
  return q;
}

}  // namespace hil::dds
