// A thin layer over Fast DDS 2.9 for the hil nodes: a loopback-only participant, typed
// writers and readers with the product's QoS, and bounded waits (no node may block
// forever on a dead peer). Topic names and QoS choices live in topics.hpp.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <optional>
#include <vector>

#include "hil/dds/security.hpp"

namespace hil::dds {

namespace fdds = eprosima::fastdds::dds;
using Duration = eprosima::fastrtps::Duration_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

// How a topic is delivered.
enum class Delivery {
  // Every sample reaches every matched reader (lockstep control loop, the run log):
  // RELIABLE, KEEP_ALL with bounded resources; a writer blocks at most 50 ms when a
  // reader lags, then the write fails and is counted.
  kEverySample,
  // Only the newest sample matters (real-time streams): RELIABLE, KEEP_LAST 1.
  kLatest,
  // A state (the node lifecycle): the writer keeps its last sample for readers that match
  // later (TRANSIENT_LOCAL, KEEP_LAST 1); readers keep every change (KEEP_ALL, bounded).
  kState,
};

// The pace of the run a participant is in, for the QoS of its endpoints (writer_qos,
// reader_qos). Lockstep: the loop runs as fast as samples go round, so each wake-up of
// Fast DDS's event thread per sample counts. Real time: the loop waits for the clock, and
// its drills (nodes killed and restarted) keep the QoS they were measured with: Fast DDS's
// NACK suppression and a 1 s liveliness lease.
enum class Pace { kRealtime, kLockstep };

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The shipped profile (dds/loopback_profile.xml); $HIL_HOME overrides the source tree.
std::string shipped_profile_path();

Duration to_duration(std::chrono::nanoseconds d);

// A writer of another participant, as discovery announced it.
struct RemoteWriter {
  std::string topic;
  std::string participant;  // its participant's name ("plant", ...); "" while that is not discovered yet
  std::string guid_prefix;  // the participant's GUID prefix, e.g. "01.0f.78.fd.9b.10.a8.17.00.00.00.00"
};

// Who else is on the domain: remote participants and their writers, kept up to date by
// discovery (its callbacks run on Fast DDS's threads).
class DiscoveredWriters {
 public:
  void participant(const std::string& prefix, const std::string& name, bool gone);
  void writer(const std::string& guid, const std::string& prefix, const std::string& topic, bool gone);
  std::vector<RemoteWriter> snapshot() const;
  std::uint64_t changes() const { return changes_.load(std::memory_order_relaxed); }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::string> names_;                              // prefix -> name
  std::map<std::string, std::pair<std::string, std::string>> writers_;  // guid -> (prefix, topic)
  std::atomic<std::uint64_t> changes_{0};
};

// Participant ids a peer probes for (the profiles' maxInitialPeersRange): 0-31.
inline constexpr int kMaxParticipantId = 32;

// One DomainParticipant with one publisher and one subscriber. Uses the user's profile
// when FASTRTPS_DEFAULT_PROFILES_FILE is set, else the shipped loopback-only profile with
// `announcement_period` (zero: the profile's) between the participant's announcements.
// With `security`, DDS Security's builtin plugins with those files (checked first:
// check_security_files).
// HIL_DDS_PARTICIPANT_ID=N sets its participant id (else Fast DDS takes the lowest free
// one): a node restarted after a SIGKILL must not reuse the killed one's, whose
// shared-memory port stays behind until a peer's health check finds it dead (seconds in
// which the peers' samples to it go nowhere).
class Participant {
 public:
  Participant(uint32_t domain_id, const std::string& node_name,
              std::chrono::nanoseconds announcement_period = std::chrono::nanoseconds::zero(),
              const std::optional<SecurityFiles>& security = std::nullopt, Pace pace = Pace::kRealtime);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::Topic* topic(const std::string& name, fdds::TypeSupport type);
  fdds::Publisher* publisher() { return publisher_; }
  fdds::Subscriber* subscriber() { return subscriber_; }
  const std::string& node_name() const { return node_name_; }
  uint32_t domain_id() const { return domain_id_; }
  Pace pace() const { return pace_; }
  bool secure() const { return !permissions_.empty(); }
  // Why an endpoint could not be made: "" or, with DDS Security, where its permission is.
  std::string refusal_hint(const char* what, const std::string& topic) const {
    return secure() ? " (DDS Security: is '" + node_name_ + "' permitted to " + what + " '" + topic + "'? see " + permissions_ + ")"
                    : "";
  }
  // The other participants' writers (this one's own are not in it).
  const DiscoveredWriters& discovered() const { return discovered_; }

 private:
  class Listener;
  uint32_t domain_id_;
  std::string node_name_;
  Pace pace_;
  std::string permissions_;  // the permissions document with DDS Security, else ""
  DiscoveredWriters discovered_;
  std::unique_ptr<Listener> listener_;  // outlives participant_
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
};

// Pulls thread_id_cache.cpp (gettid from a per-thread cache) into every executable that
// uses a Participant; returns 0.
int keep_thread_id_cache();

fdds::DataWriterQos writer_qos(Delivery d, Pace pace = Pace::kRealtime);
fdds::DataReaderQos reader_qos(Delivery d, Pace pace = Pace::kRealtime);

// A typed writer. PubSubType is the fastddsgen class (e.g. hil::msg::RotorCommandPubSubType).
template <class PubSubType>
class Writer {
 public:
  using Msg = typename PubSubType::type;

  Writer(Participant& p, const std::string& topic_name, Delivery d) : publisher_(p.publisher()) {
    writer_ = publisher_->create_datawriter(p.topic(topic_name, fdds::TypeSupport(new PubSubType())), writer_qos(d, p.pace()));
    if (writer_ == nullptr)
      throw Error("cannot create a DDS writer for topic '" + topic_name + "'" + p.refusal_hint("publish", topic_name));
  }
  ~Writer() { publisher_->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Never throws; false (and counted) when the sample could not be queued.
  bool write(const Msg& m) noexcept {
    const bool ok = writer_->write(const_cast<Msg*>(&m));
    ++(ok ? written_ : failed_writes_);
    return ok;
  }
  int matched_readers() const {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  // Waits until every matched reliable reader has acknowledged every sample.
  bool wait_acknowledged(std::chrono::nanoseconds timeout) {
    return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnOk();
  }
  uint64_t failed_writes() const { return failed_writes_; }
  uint64_t written() const { return written_; }  // samples queued: what a recorder should have

 private:
  static ReturnCode ReturnOk() { return ReturnCode::RETCODE_OK; }
  fdds::Publisher* publisher_;
  fdds::DataWriter* writer_ = nullptr;
  uint64_t failed_writes_ = 0;
  uint64_t written_ = 0;
};

template <class PubSubType>
class Reader {
 public:
  using Msg = typename PubSubType::type;

  Reader(Participant& p, const std::string& topic_name, Delivery d) : subscriber_(p.subscriber()) {
    reader_ = subscriber_->create_datareader(p.topic(topic_name, fdds::TypeSupport(new PubSubType())), reader_qos(d, p.pace()));
    if (reader_ == nullptr)
      throw Error("cannot create a DDS reader for topic '" + topic_name + "'" + p.refusal_hint("subscribe", topic_name));
  }
  ~Reader() { subscriber_->delete_datareader(reader_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Takes the oldest unread sample; false when there is none.
  bool take(Msg& out) noexcept {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data) return true;  // skip dispose/unregister notifications
    }
    return false;
  }
  // Blocks until an unread sample is available or the timeout passes.
  bool wait(std::chrono::nanoseconds timeout) noexcept { return reader_->wait_for_unread_message(to_duration(timeout)); }
  int matched_writers() const {
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  fdds::DataReader* raw() { return reader_; }

 private:
  fdds::Subscriber* subscriber_;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace hil::dds
