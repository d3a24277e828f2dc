#include "fjm/cyclone/qos.hpp"

namespace fjm::cyclone {

namespace {

// The fields shared by writers and readers, as fjm_transport's apply_common does for Fast DDS.
QosPtr common(const transport::Qos& q) {
  QosPtr p(dds_create_qos());
  dds_qos_t* d = p.get();
  dds_qset_reliability(d, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(transport::kMaxBlockingTime.count()));
  dds_qset_durability(d, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (q.keep_all) {
    dds_qset_history(d, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(d, DDS_HISTORY_KEEP_LAST, q.depth);
  }
  // AUTOMATIC with the lease asked for; else the DDS default (automatic, infinite), as on Fast DDS.
  dds_qset_liveliness(d, DDS_LIVELINESS_AUTOMATIC,
                      q.liveliness_lease ? DDS_MSECS(q.liveliness_lease->count()) : DDS_INFINITY);
  return p;
}

}  // namespace

QosPtr to_writer_qos(const transport::Qos& q) {
  QosPtr p = common(q);
  // A keep-all writer has room for kKeepAllMaxSamples (fjm_transport says why: a dead reader
  // that is still matched acknowledges nothing until its lease ends).
  if (q.keep_all)
    dds_qset_resource_limits(p.get(), transport::kKeepAllMaxSamples, DDS_LENGTH_UNLIMITED,
                             transport::kKeepAllMaxSamples);
  // What a late reader of a transient-local writer gets: Cyclone keeps the durability service's
  // history for it (default: the last 1 sample), so the table's depth goes there too.
  if (q.transient_local)
    dds_qset_durability_service(p.get(), 0, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                q.keep_all ? 0 : q.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return p;
}

QosPtr to_reader_qos(const transport::Qos& q) {
  QosPtr p = common(q);
  // A reliable keep-all reader holds at most kKeepAllReaderMaxSamples (drained by its listener;
  // a full one refuses samples and the writer repeats them: nothing is lost).
  if (q.keep_all && q.reliable)
    dds_qset_resource_limits(p.get(), transport::kKeepAllReaderMaxSamples, DDS_LENGTH_UNLIMITED,
                             transport::kKeepAllReaderMaxSamples);
  return p;
}

}  // namespace fjm::cyclone
