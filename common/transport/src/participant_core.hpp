// Internal: what a Participant shares with its writers and readers.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "fjm/transport/handshake_watch.hpp"

namespace fjm::transport::detail {

struct ParticipantCore {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  bool data_sharing = true;  // false: endpoints are created with data_sharing().off()
  bool loopback_only = false;
  bool secured = false;
  std::mutex mutex;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics;
  // Secured: the handshakes with the peers, fed by the listener (declared before it: the
  // listener points at it).
  HandshakeWatch handshakes;
  // Secured or FJM_DDS_TRACE set: discovery and authentication events (participant.cpp)
  std::unique_ptr<eprosima::fastdds::dds::DomainParticipantListener> listener;

  ParticipantCore() = default;
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;
  ~ParticipantCore();
};

}  // namespace fjm::transport::detail
