#include "fjm/transport/qos.hpp"

#include <algorithm>
#include <map>

#include "fjm/transport/participant.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace fjm::transport {

namespace {

eprosima::fastrtps::Duration_t to_duration(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<long double>(ms.count()) / 1000.0L);
}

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
