// The QoS table of the fjm topics (vendor-neutral; fjm/transport/qos_table.hpp).
#include "fjm/transport/qos_table.hpp"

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

}  // namespace fjm::transport
