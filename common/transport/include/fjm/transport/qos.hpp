// QoS of the fjm topics (deploy/ARCHITECTURE.md, topics table), as a small value type applied on
// top of the publisher's / subscriber's default QoS (which carry the XML default profiles, e.g.
// heartbeat and NACK timing), so XML tunes timing and this code fixes the semantics.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace fjm::transport {

struct Qos {
  bool reliable = true;
  bool keep_all = true;          // false: keep last `depth`
  int depth = 1;                 // history depth for keep last (and transient local)
  bool transient_local = false;  // late joiners get the last `depth` samples
  // AUTOMATIC liveliness with this lease (writer asserts every lease/4); none: infinite.
  std::optional<std::chrono::milliseconds> liveliness_lease;

  Qos& with_liveliness(std::chrono::milliseconds lease) {
    liveliness_lease = lease;
    return *this;
  }
};

// History depth of fjm/plant_state and fjm/control_command (keep last: see qos.cpp).
inline constexpr int kLockstepDepth = 1000;

Qos qos_keep_all_reliable();
Qos qos_keep_last_reliable(int depth);
Qos qos_transient_local_reliable(int depth);

// The QoS of one of the fjm topic names ("fjm/plant_state", ...), without liveliness.
// TransportError for an unknown name. tracking_error uses keep last `tracking_depth`.
Qos qos_for_topic(const std::string& topic_name, int tracking_depth = 1000);

// `base` with the fields of `qos` applied.
eprosima::fastdds::dds::DataWriterQos to_writer_qos(const Qos& qos,
                                                    eprosima::fastdds::dds::DataWriterQos base);
eprosima::fastdds::dds::DataReaderQos to_reader_qos(const Qos& qos,
                                                    eprosima::fastdds::dds::DataReaderQos base);

}  // namespace fjm::transport
