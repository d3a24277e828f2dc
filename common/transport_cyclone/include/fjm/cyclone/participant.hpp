// fjm_transport_cyclone: the Cyclone DDS (C API, ddsc) glue of the services, the second backend
// beside fjm_transport (Fast DDS). Participant: RAII owner of one Cyclone participant (and of the
// domain it creates with the configuration asked for); writers and readers share its ownership,
// so destruction order does not matter.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <string>

#include "fjm/transport/qos_table.hpp"  // TransportError

namespace fjm::cyclone {

using transport::TransportError;

struct ParticipantOptions {
  int domain_id = 0;
  // Cyclone configuration: what CYCLONEDDS_URI takes (file:// URIs and/or XML text, comma
  // separated), after kFixedConfig. Empty: $CYCLONEDDS_URI, else Cyclone's defaults.
  std::string config;
  // Participant name shown to discovery tools (entity name). Empty: Cyclone's.
  std::string name;
};

// What the code fixes in every domain's configuration, before the user's (which may override
// it): a reliable writer may hold 64 MB of unacknowledged samples (Cyclone's default WhcHigh is
// 500 kB, after which a write blocks for max_blocking_time and fails: a reader that died and
// is still matched until its lease ends acknowledges nothing, and the memory's restore of one
// iteration alone is about 500 kB; fjm_transport gives the Fast DDS keep-all writers room for
// 200 000 samples for the same reason).
inline constexpr const char* kFixedConfig =
    "<CycloneDDS><Domain Id=\"any\"><Internal><Watermarks><WhcHigh>64MB</WhcHigh>"
    "</Watermarks></Internal></Domain></CycloneDDS>";
// kFixedConfig, then `config` (or $CYCLONEDDS_URI when it is empty), comma separated.
std::string effective_config(const std::string& config);

// Whether a configuration list (as effective_config returns: comma-separated file:// URIs and XML
// fragments) enables Cyclone's shared memory (SharedMemory/Enable true in the last fragment that
// sets it). With it, only the per-tick pair goes over shared memory (endpoints.cpp).
bool shared_memory_enabled(const std::string& config);

namespace detail {
struct ParticipantCore;
}

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  explicit Participant(int domain_id, const std::string& config = {});
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  dds_entity_t raw() const;
  // The topic `topic_name` of the type described by `desc`, created on first use.
  // TransportError if the name is already used with another type.
  dds_entity_t topic(const std::string& topic_name, const dds_topic_descriptor_t* desc);

  const std::shared_ptr<detail::ParticipantCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace fjm::cyclone
