#include "hil/dds/raw_writer.hpp"

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <cstring>

namespace hil::dds {

namespace {

struct RawSample {
  const std::uint8_t* bytes = nullptr;
  std::uint32_t size = 0;
};

using eprosima::fastrtps::rtps::SerializedPayload_t;

// Writer side only: nothing reads with it.
class PassThroughType final : public fdds::TopicDataType {
 public:
  PassThroughType(const std::string& type_name, std::uint32_t max_bytes) {
    setName(type_name.c_str());
    m_typeSize = max_bytes;
    m_isGetKeyDefined = false;  // no hil type has a key
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto* s = static_cast<const RawSample*>(data);
    if (s->size > payload->max_size || s->size < 4) return false;
    std::memcpy(payload->data, s->bytes, s->size);
    payload->length = s->size;
    // The encapsulation header's representation id: 0x0001 CDR little-endian, 0x0000 big.
    payload->encapsulation = s->bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const std::uint32_t size = static_cast<const RawSample*>(data)->size;
    return [size] { return size; };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace

fdds::TypeSupport raw_type(const std::string& type_name, std::uint32_t max_bytes) {
  return fdds::TypeSupport(new PassThroughType(type_name, std::max(max_bytes, 4u)));
}

RawWriter::RawWriter(Participant& p, const std::string& topic_name, fdds::TypeSupport type, const fdds::DataWriterQos& qos)
    : publisher_(p.publisher()) {
  const std::string type_name = type.get_type_name();
  writer_ = publisher_->create_datawriter(p.topic(topic_name, std::move(type)), qos);
  if (writer_ == nullptr)
    throw Error("cannot create a DDS writer for topic '" + topic_name + "' of type " + type_name + p.refusal_hint("publish", topic_name));
}

RawWriter::~RawWriter() { publisher_->delete_datawriter(writer_); }

ReturnCode RawWriter::write(const std::uint8_t* bytes, std::uint32_t size) {
  RawSample raw{bytes, size};
  return writer_->write(&raw, fdds::HANDLE_NIL);
}

int RawWriter::matched_readers() const {
  fdds::PublicationMatchedStatus s;
  writer_->get_publication_matched_status(s);
  return s.current_count;
}

bool RawWriter::wait_acknowledged(std::chrono::nanoseconds timeout) {
  return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode::RETCODE_OK;
}

}  // namespace hil::dds
