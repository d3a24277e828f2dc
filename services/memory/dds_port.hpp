// The DDS side of the node port (fjm/nodes/port.hpp) for fjm-memory: an Outbox over a
// fjm::transport::Writer (publish = write, matched = its matched readers). A local adapter
// until the shared one (fjm/dds_ports.hpp in common/app) is on this branch; it may replace it.
#pragma once

#include <string>
#include <utility>

#include "fjm/nodes/port.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/writer.hpp"

namespace fjm::memory {

template <class T, class PubSubType>
class WriterOutbox : public nodes::Outbox<T> {
 public:
  // The topic's QoS from its name (fjm::transport::qos_for_topic).
  WriterOutbox(transport::Participant& participant, const std::string& topic,
               transport::WriterEvents events = {})
      : writer_(participant, topic, transport::qos_for_topic(topic), std::move(events)) {}
  bool publish(const T& sample) override { return writer_.write(sample); }
  int matched() const override { return writer_.matched_count(); }

 private:
  transport::Writer<T, PubSubType> writer_;
};

}  // namespace fjm::memory
