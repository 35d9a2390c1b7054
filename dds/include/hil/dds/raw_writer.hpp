// A writer of samples that are serialized already (encapsulation header + CDR, as a run log
// holds them), published under their recorded type name, byte for byte: a typed reader of
// that type (the ground station, a user's tool) matches and decodes them. `hil replay` plays
// a log with it.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "hil/dds/dds.hpp"

namespace hil::dds {

// The type of the raw samples of `type_name`, sized for its largest (at least 4 bytes). One
// per type name and participant: topics of one type share it.
fdds::TypeSupport raw_type(const std::string& type_name, std::uint32_t max_bytes);

class RawWriter {
 public:
  RawWriter(Participant& p, const std::string& topic_name, fdds::TypeSupport type, const fdds::DataWriterQos& qos);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  // RETCODE_TIMEOUT: the history is full and a reliable reader lags.
  ReturnCode write(const std::uint8_t* bytes, std::uint32_t size);
  int matched_readers() const;
  // Waits until every matched reliable reader has acknowledged every sample.
  bool wait_acknowledged(std::chrono::nanoseconds timeout);

 private:
  fdds::Publisher* publisher_;
  fdds::DataWriter* writer_ = nullptr;
};

}  // namespace hil::dds
