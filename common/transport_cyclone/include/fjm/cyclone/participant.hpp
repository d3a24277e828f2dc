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
// kFixedConfig, then `config` (or $CYCLONEDDS_URI when it is empty), then, when the calling
// thread runs at a real-time policy, realtime_threads_config() of its priority; comma separated.
std::string effective_config(const std::string& config);

// The real-time mode (--rt-priority N): every thread Cyclone creates inherits the policy and
// priority of the thread that creates the participant, so its housekeeping threads would share
// the tick path's priority. Measured (perf sched, plant and controller on one CPU at SCHED_FIFO
// 50): "tev" sends the participant announcements (SPDP, to every participant index's port,
// every SPDPInterval) in bursts of 150-300 us, and it preempted the plant's period thread (N - 1)
// twice a second in each process: 28 of the 46 delays over 100 us of that thread in a 6 s trial.
// So under SCHED_FIFO or SCHED_RR at `priority` this returns a configuration fragment that puts
// the housekeeping threads "tev" (timed events: announcements, heartbeats), "gc" and
// "dq.builtins" (discovery data) at SCHED_FIFO priority - 2, below the period thread; at priority
// 1 or 2 (no room below the period thread) at normal scheduling. The receive threads ("recv",
// "recvUC", "recvMC"; they deliver the samples to the listeners) and "dq.user" keep the
// inherited priority. Other policies: "". It comes last in effective_config: Cyclone takes the
// first <Thread> entry of a name, so a user's configuration that sets one of these threads wins.
std::string realtime_threads_config(int policy, int priority);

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
