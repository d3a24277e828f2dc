// Reader<T, PubSubType>: one topic + DataReader on a Participant's subscriber.
//
// With a callback, every valid sample is taken and handed to it from on_data_available (a Fast
// DDS thread: answering from there is the low-latency path). Without one, poll with take().
#pragma once

#include <chrono>
#include <condition_variable>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "fjm/transport/match_count.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"

namespace fjm::transport {

// Optional callbacks, invoked from Fast DDS threads (keep them short, do not throw).
struct ReaderEvents {
  std::function<void(const eprosima::fastdds::dds::SubscriptionMatchedStatus&)> on_matched;
  std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)>
      on_liveliness_changed;
};

// Inside a Reader's callback: the 12-byte GUID prefix of the participant that wrote the sample
// being handled (true); false outside a callback or when Fast DDS did not say.
bool delivering_participant(unsigned char prefix[12]);

namespace detail {

// Sets the writer that delivering_participant() reports, for its lifetime (this thread).
class Delivering {
 public:
  explicit Delivering(const eprosima::fastdds::dds::InstanceHandle_t* writer);
  ~Delivering();
  Delivering(const Delivering&) = delete;
  Delivering& operator=(const Delivering&) = delete;

 private:
  const eprosima::fastdds::dds::InstanceHandle_t* previous_;
};

class ReaderBase : private eprosima::fastdds::dds::DataReaderListener {
 public:
  // Takes and dispatches the available samples; empty: leave them for take().
  using Drain = std::function<void(eprosima::fastdds::dds::DataReader*)>;

  ReaderBase(Participant& participant, const std::string& topic_name,
             eprosima::fastdds::dds::TypeSupport type, const Qos& qos, ReaderEvents events,
             Drain drain);
  ~ReaderBase() override;
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  // Blocks until at least `min_count` writers are matched; false on timeout.
  bool wait_for_matched(std::chrono::milliseconds timeout, int min_count = 1) const;
  int matched_count() const;
  const std::string& topic_name() const { return topic_name_; }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }

 protected:
  bool take_raw(void* sample);

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader*) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus&) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus&) override;
  void on_requested_incompatible_qos(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedIncompatibleQosStatus&) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus&) override;
  void on_sample_rejected(eprosima::fastdds::dds::DataReader*,
                          const eprosima::fastdds::dds::SampleRejectedStatus&) override;

 public:
  // Samples Fast DDS reported lost (a gap a reliable writer could not repair, or one it dropped
  // before delivery, e.g. larger than the type's bound) or rejected (history full).
  long lost_count() const { return lost_.load(); }
  long rejected_count() const { return rejected_.load(); }

 private:
  std::atomic<long> lost_{0}, rejected_{0};
  std::shared_ptr<ParticipantCore> core_;
  std::string topic_name_;
  ReaderEvents events_;
  Drain drain_;
  MatchCount matched_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace detail

template <class T, class PubSubType>
class Reader : public detail::ReaderBase {
 public:
  using Callback = std::function<void(const T&)>;

  Reader(Participant& participant, const std::string& topic_name, const Qos& qos,
         Callback on_data = {}, ReaderEvents events = {})
      : ReaderBase(participant, topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubType()),
                   qos, std::move(events), make_drain(std::move(on_data))) {}

  // Polling: the next valid sample, false if none is available.
  bool take(T& out) { return take_raw(&out); }

 private:
  static Drain make_drain(Callback on_data) {
    if (!on_data) return {};
    return [on_data = std::move(on_data)](eprosima::fastdds::dds::DataReader* reader) {
      T sample;
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) {
          detail::Delivering from(&info.publication_handle);
          on_data(sample);
        }
      }
    };
  }
};

}  // namespace fjm::transport
