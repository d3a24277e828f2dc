// The QoS table of the fjm topics (deploy/docs/architecture.md, topics table) as a vendor-neutral
// value type, and the vendor-neutral statuses the readers and writers report. No DDS here:
// fjm_transport (Fast DDS, qos.hpp: to_writer_qos / to_reader_qos) and fjm_transport_cyclone
// (Cyclone DDS, fjm/cyclone/qos.hpp) map the same Qos onto their vendor's QoS, so both vendors
// apply the same semantics to every topic.
#pragma once

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace fjm::transport {

// Every failure of the DDS glue (missing profile file, entity not created, ...).
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

// History depth of fjm/plant_state and fjm/control_command (keep last: see qos_table.cpp).
inline constexpr int kLockstepDepth = 1000;
// Liveliness lease of fjm/control_command as the plant and the controller create it (the plant
// aborts a trial when no live command writer is left).
inline constexpr std::chrono::milliseconds kCommandLivelinessLease{1000};
// Resource limits of the keep-all endpoints (qos.cpp says why): a writer has room for 200 000
// samples, a reliable reader for 5000.
inline constexpr int kKeepAllMaxSamples = 200000;
inline constexpr int kKeepAllReaderMaxSamples = 5000;
// How long a reliable write may block on a full history (both vendors' default).
inline constexpr std::chrono::milliseconds kMaxBlockingTime{100};

Qos qos_keep_all_reliable();
Qos qos_keep_last_reliable(int depth);
Qos qos_transient_local_reliable(int depth);

// The QoS of one of the fjm topic names ("fjm/plant_state", ...), without liveliness.
// TransportError for an unknown name. tracking_error uses keep last `tracking_depth`.
Qos qos_for_topic(const std::string& topic_name, int tracking_depth = 1000);

// The ten topic names, in the order of idl/fjm.idl.
inline constexpr const char* kTopicNames[] = {
    "fjm/trial_command",    "fjm/plant_state",       "fjm/control_command",
    "fjm/tracking_error",   "fjm/iteration_summary", "fjm/learning_chunk",
    "fjm/learning_restore", "fjm/learning_committed", "fjm/resume_request",
    "fjm/resume_reply"};

// Vendor-neutral statuses (the DDS specification's fields, as both vendors report them).
struct MatchedStatus {
  int current_count = 0;         // peers matched now
  int current_count_change = 0;  // since the last report
};
struct LivelinessStatus {
  int alive_count = 0;  // writers alive now
  int not_alive_count = 0;
  int alive_count_change = 0;
  int not_alive_count_change = 0;
};

}  // namespace fjm::transport
