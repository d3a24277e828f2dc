#include "fjm/transport/qos.hpp"

#include <algorithm>
#include <map>

#include "fjm/transport/participant.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace fjm::transport {

namespace {

Qos keep_last(int depth, bool transient_local) {
  if (depth < 1) throw TransportError("history depth must be >= 1, got " + std::to_string(depth));
  Qos q;
  q.keep_all = false;
  q.depth = depth;
  q.transient_local = transient_local;
  return q;
}

eprosima::fastrtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<long double>(ms.count()) / 1000.0L);
}

constexpr int kKeepAllMaxSamples = 200000;
constexpr int kKeepAllReaderMaxSamples = 5000;

// Fields shared by DataWriterQos and DataReaderQos.
template <class EndpointQos>
void apply_common(const Qos& q, EndpointQos& e) {
  e.reliability().kind =
      q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  e.durability().kind =
      q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  if (q.keep_all) {
    e.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    // A reader that died keeps its match until its participant's lease expires (10 s in the
    // profile) and acknowledges nothing meanwhile, so a keep-all writer's history grows by one
    // sample per tick: with Fast DDS's default limit of 5000 samples the plant's writes block and
    // fail 1 s (5 kHz) into the next trial. Room for 200 000 samples (40 s at 5 kHz, about 30 MB
    // at most; memory is only allocated as the history grows) outlasts the lease.
    auto& limits = e.resource_limits();
    limits.max_samples = kKeepAllMaxSamples;
    limits.max_samples_per_instance = kKeepAllMaxSamples;
  } else {
    e.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    e.history().depth = q.depth;
    // Fast DDS rejects a depth above max_samples_per_instance (400 by default).
    auto& limits = e.resource_limits();
    if (limits.max_samples_per_instance > 0)
      limits.max_samples_per_instance = std::max(limits.max_samples_per_instance, q.depth);
    if (limits.max_samples > 0) limits.max_samples = std::max(limits.max_samples, q.depth);
  }
  if (q.liveliness_lease) {
    e.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    e.liveliness().lease_duration = to_duration(*q.liveliness_lease);
  }
}

}  // namespace

Qos qos_keep_all_reliable() { return Qos{}; }
Qos qos_keep_last_reliable(int depth) { return keep_last(depth, false); }
Qos qos_transient_local_reliable(int depth) { return keep_last(depth, true); }

Qos qos_for_topic(const std::string& topic_name, int tracking_depth) {
  if (topic_name == "fjm/trial_command") return qos_keep_last_reliable(1);
  if (topic_name == "fjm/tracking_error") return qos_keep_last_reliable(tracking_depth);
  if (topic_name == "fjm/iteration_summary") return qos_transient_local_reliable(256);
  // The per-tick pair keeps the last kLockstepDepth samples, not all: a reader that died stays
  // matched until its participant's lease expires and acknowledges nothing, and Fast DDS 2.9
  // grows a writer's per-reader change list by one element per sample (a reallocation and copy
  // of the whole list each time: quadratic, it made every iteration 2-5 times slower until the
  // lease expired). Keep last bounds that list. Nothing is lost for a live reader in lockstep:
  // the plant writes state i+1 only after command i, which answered state i (and the controller
  // writes one command per state), so at most one sample per topic is ever unacknowledged; in
  // --realtime a controller more than kLockstepDepth ticks behind loses the oldest states.
  if (topic_name == "fjm/plant_state" || topic_name == "fjm/control_command")
    return qos_keep_last_reliable(kLockstepDepth);
  if (topic_name == "fjm/learning_chunk" || topic_name == "fjm/learning_restore" ||
      topic_name == "fjm/learning_committed" || topic_name == "fjm/resume_request" ||
      topic_name == "fjm/resume_reply") {
    return qos_keep_all_reliable();
  }
  throw TransportError("unknown fjm topic '" + topic_name + "'");
}

fdds::DataWriterQos to_writer_qos(const Qos& qos, fdds::DataWriterQos base) {
  apply_common(qos, base);
  if (qos.liveliness_lease) {
    // The writer must assert well within the lease it offers.
    base.liveliness().announcement_period = to_duration(*qos.liveliness_lease / 4);
  }
  return base;
}

fdds::DataReaderQos to_reader_qos(const Qos& qos, fdds::DataReaderQos base) {
  apply_common(qos, base);
  if (qos.keep_all && qos.reliable) {
    // A reader's history is drained by its listener (every fjm reader takes each sample as it
    // comes), so it holds few samples; the bound is for a listener held up under a flood: a
    // reliable keep-all reader with a full history refuses new samples and the writer repeats
    // them later (nothing is lost; the writer's own history, above, absorbs the wait).
    auto& limits = base.resource_limits();
    limits.max_samples = kKeepAllReaderMaxSamples;
    limits.max_samples_per_instance = kKeepAllReaderMaxSamples;
  }
  return base;
}

}  // namespace fjm::transport
