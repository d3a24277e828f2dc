// The Cyclone DDS side of the QoS table (fjm/transport/qos_table.hpp): the same semantics as
// fjm_transport's to_writer_qos / to_reader_qos on Fast DDS (reliability, history, durability,
// liveliness, resource limits), as a dds_qos_t.
#pragma once

#include <dds/dds.h>

#include <memory>

#include "fjm/transport/qos_table.hpp"

namespace fjm::cyclone {

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr to_writer_qos(const transport::Qos& qos);
QosPtr to_reader_qos(const transport::Qos& qos);

}  // namespace fjm::cyclone
