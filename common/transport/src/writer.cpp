#include "fjm/transport/writer.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <spdlog/spdlog.h>

#include "participant_core.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace fjm::transport::detail {

WriterBase::WriterBase(Participant& participant, const std::string& topic_name,
                       fdds::TypeSupport type, const Qos& qos, WriterEvents events)
    : core_(participant.core()), topic_name_(topic_name), events_(std::move(events)) {
  fdds::Topic* topic = participant.topic(topic_name, type);
  fdds::Publisher* publisher = participant.publisher();
  fdds::DataWriterQos writer_qos = to_writer_qos(qos, publisher->get_default_datawriter_qos());
  if (!core_->data_sharing) writer_qos.data_sharing().off();
  writer_ = publisher->create_datawriter(topic, writer_qos, this);
  if (writer_ == nullptr) {
    throw TransportError("Fast DDS could not create a writer on '" + topic_name +
                         "' (inconsistent QoS? see the Fast DDS error log)");
  }
}

WriterBase::~WriterBase() {
  writer_->set_listener(nullptr);
  core_->publisher->delete_datawriter(writer_);
}

bool WriterBase::write_raw(const void* sample) {
  // The DDS C++ API takes void* but does not modify the sample.
  return writer_->write(const_cast<void*>(sample));
}

bool WriterBase::wait_for_matched(std::chrono::milliseconds timeout, int min_count) const {
  return matched_.wait(timeout, min_count);
}

int WriterBase::matched_count() const { return matched_.get(); }

void WriterBase::on_publication_matched(fdds::DataWriter*,
                                        const fdds::PublicationMatchedStatus& status) {
  matched_.set(status.current_count);
  if (events_.on_matched) events_.on_matched(status);
}

void WriterBase::on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& status) {
  if (events_.on_liveliness_lost) events_.on_liveliness_lost(status);
}

void WriterBase::on_offered_incompatible_qos(fdds::DataWriter*,
                                             const fdds::OfferedIncompatibleQosStatus& status) {
  spdlog::warn("writer '{}': a reader requested incompatible QoS (policy id {})", topic_name_,
               status.last_policy_id);
}

}  // namespace fjm::transport::detail
