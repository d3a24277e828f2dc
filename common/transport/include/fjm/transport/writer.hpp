// Writer<T, PubSubType>: one topic + DataWriter on a Participant's publisher.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/core/status/BaseStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "fjm/transport/match_count.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"

namespace fjm::transport {

// Optional callbacks, invoked from Fast DDS threads (keep them short, do not throw).
struct WriterEvents {
  std::function<void(const eprosima::fastdds::dds::PublicationMatchedStatus&)> on_matched;
  std::function<void(const eprosima::fastdds::dds::LivelinessLostStatus&)> on_liveliness_lost;
};

namespace detail {

class WriterBase : private eprosima::fastdds::dds::DataWriterListener {
 public:
  WriterBase(Participant& participant, const std::string& topic_name,
             eprosima::fastdds::dds::TypeSupport type, const Qos& qos, WriterEvents events);
  ~WriterBase() override;
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  // Blocks until at least `min_count` readers are matched; false on timeout.
  bool wait_for_matched(std::chrono::milliseconds timeout, int min_count = 1) const;
  int matched_count() const;
  const std::string& topic_name() const { return topic_name_; }
  eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 protected:
  bool write_raw(const void* sample);

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus&) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                          const eprosima::fastdds::dds::LivelinessLostStatus&) override;
  void on_offered_incompatible_qos(
      eprosima::fastdds::dds::DataWriter*,
      const eprosima::fastdds::dds::OfferedIncompatibleQosStatus&) override;

  std::shared_ptr<ParticipantCore> core_;
  std::string topic_name_;
  WriterEvents events_;
  MatchCount matched_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace detail

template <class T, class PubSubType>
class Writer : public detail::WriterBase {
 public:
  Writer(Participant& participant, const std::string& topic_name, const Qos& qos,
         WriterEvents events = {})
      : WriterBase(participant, topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubType()),
                   qos, std::move(events)) {}

  // False if Fast DDS refused the sample (e.g. keep-all history full past max_blocking_time).
  bool write(const T& sample) { return write_raw(&sample); }
};

}  // namespace fjm::transport
