#include "fjm/transport/reader.hpp"

#include <exception>

#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <spdlog/spdlog.h>

#include "participant_core.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace fjm::transport {

namespace {
thread_local const fdds::InstanceHandle_t* t_delivering = nullptr;
}

bool delivering_participant(unsigned char prefix[12]) {
  // SampleInfo::publication_handle is the writer's GUID: prefix (participant) then entity id
  if (t_delivering == nullptr || !t_delivering->isDefined()) return false;
  for (int i = 0; i < 12; ++i) prefix[i] = t_delivering->value[i];
  return true;
}

}  // namespace fjm::transport

namespace fjm::transport::detail {

Delivering::Delivering(const fdds::InstanceHandle_t* writer) : previous_(t_delivering) {
  t_delivering = writer;
}
Delivering::~Delivering() { t_delivering = previous_; }

ReaderBase::ReaderBase(Participant& participant, const std::string& topic_name,
                       fdds::TypeSupport type, const Qos& qos, ReaderEvents events, Drain drain)
    : core_(participant.core()),
      topic_name_(topic_name),
      events_(std::move(events)),
      drain_(std::move(drain)) {
  fdds::Topic* topic = participant.topic(topic_name, type);
  fdds::Subscriber* subscriber = participant.subscriber();
  fdds::DataReaderQos reader_qos = to_reader_qos(qos, subscriber->get_default_datareader_qos());
  if (!core_->data_sharing) reader_qos.data_sharing().off();
  reader_ = subscriber->create_datareader(topic, reader_qos, this);
  if (reader_ == nullptr) {
    throw TransportError("Fast DDS could not create a reader on '" + topic_name +
                         "' (inconsistent QoS? see the Fast DDS error log)");
  }
}

ReaderBase::~ReaderBase() {
  reader_->set_listener(nullptr);
  if (lost_ > 0 || rejected_ > 0)
    spdlog::info("reader '{}': totals: {} samples lost before delivery, {} rejected", topic_name_,
                 lost_.load(), rejected_.load());
  core_->subscriber->delete_datareader(reader_);
}

bool ReaderBase::take_raw(void* sample) {
  fdds::SampleInfo info;
  while (reader_->take_next_sample(sample, &info) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) return true;
  }
  return false;
}

bool ReaderBase::wait_for_matched(std::chrono::milliseconds timeout, int min_count) const {
  return matched_.wait(timeout, min_count);
}

int ReaderBase::matched_count() const { return matched_.get(); }

void ReaderBase::on_data_available(fdds::DataReader* reader) {
  if (!drain_) return;
  try {
    drain_(reader);
  } catch (const std::exception& e) {
    spdlog::error("reader '{}': data callback threw: {}", topic_name_, e.what());
  } catch (...) {
    spdlog::error("reader '{}': data callback threw", topic_name_);
  }
}

void ReaderBase::on_subscription_matched(fdds::DataReader*,
                                         const fdds::SubscriptionMatchedStatus& status) {
  matched_.set(status.current_count);
  if (events_.on_matched) events_.on_matched(status);
}

void ReaderBase::on_liveliness_changed(fdds::DataReader*,
                                       const fdds::LivelinessChangedStatus& status) {
  if (events_.on_liveliness_changed) events_.on_liveliness_changed(status);
}

void ReaderBase::on_requested_incompatible_qos(
    fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& status) {
  spdlog::warn("reader '{}': a writer offers incompatible QoS (policy id {})", topic_name_,
               status.last_policy_id);
}

// Counted, and logged at the first one of each reader (a flood must not flood the log); the
// destructor logs the totals.
void ReaderBase::on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) {
  if (lost_.fetch_add(status.total_count_change) == 0)
    spdlog::warn("reader '{}': {} sample(s) lost before delivery (dropped by Fast DDS: larger "
                 "than the type's bound, or a gap the writer could not repair); counted, logged once",
                 topic_name_, status.total_count_change);
}

void ReaderBase::on_sample_rejected(fdds::DataReader*, const fdds::SampleRejectedStatus& status) {
  if (rejected_.fetch_add(status.total_count_change) == 0)
    spdlog::warn("reader '{}': {} sample(s) rejected (reason {}); counted, logged once", topic_name_,
                 status.total_count_change, static_cast<int>(status.last_reason));
}

}  // namespace fjm::transport::detail
