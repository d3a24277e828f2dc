// Internal: what a Participant shares with its writers and readers.
#pragma once

#include <dds/dds.h>

#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace fjm::cyclone::detail {

struct ParticipantCore {
  int domain_id = 0;
  dds_entity_t participant = 0;
  // The configuration enables shared memory (iceoryx): see keep_off_shared_memory (endpoints.cpp).
  bool shared_memory = false;
  std::mutex mutex;
  std::map<std::string, std::pair<dds_entity_t, const dds_topic_descriptor_t*>> topics;

  ParticipantCore() = default;
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;
  ~ParticipantCore();
};

}  // namespace fjm::cyclone::detail
