#include "fjm/cyclone/endpoints.hpp"

#include <spdlog/spdlog.h>

#include <exception>

#include "fjm/cyclone/convert.hpp"
#include "fjm/cyclone/qos.hpp"
#include "participant_core.hpp"

namespace fjm::cyclone {

namespace {

constexpr int kBatch = 16;

// Shared memory (a configuration with SharedMemory/Enable, e.g. deploy/cyclonedds_shm.xml, with
// iceoryx's RouDi running) carries the per-tick pair only: in lockstep at most one sample of each
// is unacknowledged. iceoryx's subscriber queue (256 samples) drops the oldest samples of a longer
// burst whatever the reliability (over it the memory lost the first rows of a re-sent trace), and
// a shared-memory reader took nothing of a local writer that was off shared memory. Cyclone puts
// an endpoint on shared memory only with an infinite deadline, so with shared memory on, every
// writer and reader of the other topics gets a finite one (a year: never missed). The two sides
// then match each other; a Fast DDS writer (infinite) does not match such a reader, so a cell with
// shared memory runs every service on Cyclone (a reader elsewhere, requesting infinite, matches).
constexpr dds_duration_t kOffSharedMemoryDeadline = DDS_SECS(365LL * 24 * 3600);
void keep_off_shared_memory(const detail::ParticipantCore& core, const std::string& topic,
                            dds_qos_t* q) {
  if (!core.shared_memory || topic == "fjm/plant_state" || topic == "fjm/control_command") return;
  dds_qset_deadline(q, kOffSharedMemoryDeadline);
}

// Cyclone's loans of up to kBatch samples, returned on scope exit.
struct Loan {
  dds_entity_t reader;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t infos[kBatch];
  int n = 0;
  explicit Loan(dds_entity_t r) : reader(r) {}
  int take(int max = kBatch) {
    give_back();
    n = dds_take(reader, samples, infos, static_cast<size_t>(max), static_cast<uint32_t>(max));
    return n;
  }
  void give_back() {
    if (n > 0) dds_return_loan(reader, samples, n);
    n = 0;
    samples[0] = nullptr;
  }
  ~Loan() { give_back(); }
};

template <class T>
dds_return_t write_one(dds_entity_t writer, const void* cpp) {
  typename CType<T>::type c;
  to_c(*static_cast<const T*>(cpp), c);
  return dds_write(writer, &c);
}

template <class T>
void drain(dds_entity_t reader, const std::function<void(const void*)>& sink) {
  Loan loan(reader);
  T sample;
  int n;
  while ((n = loan.take()) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!loan.infos[i].valid_data) continue;
      from_c(*static_cast<const typename CType<T>::type*>(loan.samples[i]), sample);
      sink(&sample);
    }
  }
}

template <class T>
bool take_one(dds_entity_t reader, void* cpp) {
  Loan loan(reader);
  while (loan.take(1) > 0) {
    if (!loan.infos[0].valid_data) continue;
    from_c(*static_cast<const typename CType<T>::type*>(loan.samples[0]), *static_cast<T*>(cpp));
    return true;
  }
  return false;
}

template <class T>
const TypeOps kOps{CType<T>::desc(), &write_one<T>, &drain<T>, &take_one<T>};

}  // namespace

#define FJM_CYCLONE_OPS(T) \
  template <> const TypeOps& type_ops<fjm::T>() { return kOps<fjm::T>; }
FJM_CYCLONE_OPS(TrialCommand)
FJM_CYCLONE_OPS(PlantState)
FJM_CYCLONE_OPS(ControlCommand)
FJM_CYCLONE_OPS(TrackingError)
FJM_CYCLONE_OPS(IterationSummary)
FJM_CYCLONE_OPS(LearningChunk)
FJM_CYCLONE_OPS(LearningCommitted)
FJM_CYCLONE_OPS(ResumeRequest)
FJM_CYCLONE_OPS(ResumeReply)
#undef FJM_CYCLONE_OPS

namespace detail {

// ---- writer ----

WriterBase::WriterBase(Participant& p, const std::string& topic_name, const TypeOps& ops,
                       const transport::Qos& qos, WriterEvents events)
    : core_(p.core()), ops_(ops), topic_name_(topic_name), events_(std::move(events)) {
  const dds_entity_t topic = p.topic(topic_name, ops.desc);
  dds_listener_t* l = dds_create_listener(this);
  dds_lset_publication_matched(l, &WriterBase::on_publication_matched);
  dds_lset_offered_incompatible_qos(l, &WriterBase::on_offered_incompatible_qos);
  QosPtr wq = to_writer_qos(qos);
  keep_off_shared_memory(*core_, topic_name, wq.get());
  writer_ = dds_create_writer(core_->participant, topic, wq.get(), l);
  dds_delete_listener(l);
  if (writer_ < 0)
    throw TransportError("Cyclone DDS could not create a writer on '" + topic_name +
                         "': " + dds_strretcode(writer_));
}

WriterBase::~WriterBase() {
  dds_set_listener(writer_, nullptr);
  dds_delete(writer_);
}

bool WriterBase::write_raw(const void* cpp) { return ops_.write(writer_, cpp) == DDS_RETCODE_OK; }

bool WriterBase::wait_for_matched(std::chrono::milliseconds timeout, int min_count) const {
  return matched_.wait(timeout, min_count);
}

int WriterBase::matched_count() const { return matched_.get(); }

void WriterBase::on_publication_matched(dds_entity_t, dds_publication_matched_status_t st, void* arg) {
  auto* self = static_cast<WriterBase*>(arg);
  self->matched_.set(static_cast<int>(st.current_count));
  if (self->events_.on_matched)
    self->events_.on_matched({static_cast<int>(st.current_count), st.current_count_change});
}

void WriterBase::on_offered_incompatible_qos(dds_entity_t, dds_offered_incompatible_qos_status_t st,
                                             void* arg) {
  spdlog::warn("writer '{}': a reader requested incompatible QoS (policy id {})",
               static_cast<WriterBase*>(arg)->topic_name_, st.last_policy_id);
}

// ---- reader ----

ReaderBase::ReaderBase(Participant& p, const std::string& topic_name, const TypeOps& ops,
                       const transport::Qos& qos, ReaderEvents events, Sink sink)
    : core_(p.core()), ops_(ops), topic_name_(topic_name), events_(std::move(events)),
      sink_(std::move(sink)) {
  const dds_entity_t topic = p.topic(topic_name, ops.desc);
  dds_listener_t* l = dds_create_listener(this);
  if (sink_) dds_lset_data_available(l, &ReaderBase::on_data_available);
  dds_lset_subscription_matched(l, &ReaderBase::on_subscription_matched);
  dds_lset_liveliness_changed(l, &ReaderBase::on_liveliness_changed);
  dds_lset_requested_incompatible_qos(l, &ReaderBase::on_requested_incompatible_qos);
  dds_lset_sample_lost(l, &ReaderBase::on_sample_lost);
  dds_lset_sample_rejected(l, &ReaderBase::on_sample_rejected);
  QosPtr rq = to_reader_qos(qos);
  keep_off_shared_memory(*core_, topic_name, rq.get());
  reader_ = dds_create_reader(core_->participant, topic, rq.get(), l);
  dds_delete_listener(l);
  if (reader_ < 0)
    throw TransportError("Cyclone DDS could not create a reader on '" + topic_name +
                         "': " + dds_strretcode(reader_));
}

ReaderBase::~ReaderBase() {
  dds_set_listener(reader_, nullptr);  // waits for a callback in progress
  if (lost_ > 0 || rejected_ > 0)
    spdlog::info("reader '{}': totals: {} samples lost before delivery, {} rejected", topic_name_,
                 lost_.load(), rejected_.load());
  dds_delete(reader_);
}

bool ReaderBase::wait_for_matched(std::chrono::milliseconds timeout, int min_count) const {
  return matched_.wait(timeout, min_count);
}

int ReaderBase::matched_count() const { return matched_.get(); }

void ReaderBase::on_data_available(dds_entity_t reader, void* arg) {
  auto* self = static_cast<ReaderBase*>(arg);
  try {
    self->ops_.drain(reader, self->sink_);
  } catch (const std::exception& e) {
    spdlog::error("reader '{}': data callback threw: {}", self->topic_name_, e.what());
  } catch (...) {
    spdlog::error("reader '{}': data callback threw", self->topic_name_);
  }
}

void ReaderBase::on_subscription_matched(dds_entity_t, dds_subscription_matched_status_t st, void* arg) {
  auto* self = static_cast<ReaderBase*>(arg);
  self->matched_.set(static_cast<int>(st.current_count));
  if (self->events_.on_matched)
    self->events_.on_matched({static_cast<int>(st.current_count), st.current_count_change});
}

void ReaderBase::on_liveliness_changed(dds_entity_t, dds_liveliness_changed_status_t st, void* arg) {
  auto* self = static_cast<ReaderBase*>(arg);
  if (self->events_.on_liveliness_changed)
    self->events_.on_liveliness_changed({static_cast<int>(st.alive_count),
                                         static_cast<int>(st.not_alive_count),
                                         st.alive_count_change, st.not_alive_count_change});
}

void ReaderBase::on_requested_incompatible_qos(dds_entity_t,
                                               dds_requested_incompatible_qos_status_t st, void* arg) {
  spdlog::warn("reader '{}': a writer offers incompatible QoS (policy id {})",
               static_cast<ReaderBase*>(arg)->topic_name_, st.last_policy_id);
}

// Counted, and logged at the first one of each reader; the destructor logs the totals.
void ReaderBase::on_sample_lost(dds_entity_t, dds_sample_lost_status_t st, void* arg) {
  auto* self = static_cast<ReaderBase*>(arg);
  if (self->lost_.fetch_add(st.total_count_change) == 0)
    spdlog::warn("reader '{}': {} sample(s) lost before delivery (a gap the writer could not "
                 "repair); counted, logged once", self->topic_name_, st.total_count_change);
}

void ReaderBase::on_sample_rejected(dds_entity_t, dds_sample_rejected_status_t st, void* arg) {
  auto* self = static_cast<ReaderBase*>(arg);
  if (self->rejected_.fetch_add(st.total_count_change) == 0)
    spdlog::warn("reader '{}': {} sample(s) rejected (reason {}); counted, logged once",
                 self->topic_name_, st.total_count_change, static_cast<int>(st.last_reason));
}

}  // namespace detail

}  // namespace fjm::cyclone
