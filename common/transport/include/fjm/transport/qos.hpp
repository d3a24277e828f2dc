// The Fast DDS side of the QoS table (fjm/transport/qos_table.hpp): a Qos applied on
// top of the publisher's / subscriber's default QoS (which carry the XML default profiles, e.g.
// heartbeat and NACK timing), so XML tunes timing and this code fixes the semantics.
#pragma once

#include <string>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "fjm/transport/qos_table.hpp"

namespace fjm::transport {

// `base` with the fields of `qos` applied.
eprosima::fastdds::dds::DataWriterQos to_writer_qos(const Qos& qos,
                                                    eprosima::fastdds::dds::DataWriterQos base);
eprosima::fastdds::dds::DataReaderQos to_reader_qos(const Qos& qos,
                                                    eprosima::fastdds::dds::DataReaderQos base);

}  // namespace fjm::transport
