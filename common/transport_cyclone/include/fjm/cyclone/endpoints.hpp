// Writer<T> / Reader<T> of fjm_transport_cyclone: one topic and one Cyclone writer or reader,
// for the C++ wire types of fastddsgen (fjm::PlantState, ...); each sample is converted to and
// from idlc's C type (fjm/cyclone/convert.hpp) at the boundary, so the service logic sees the
// same classes on both vendors. Instantiated for the nine types of idl/fjm.idl (endpoints.cpp).
//
// With a callback, a reader takes every valid sample and hands it over from Cyclone's listener
// (a Cyclone thread: answering from there is the low-latency path, as with Fast DDS).
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "fjm/cyclone/participant.hpp"
#include "fjm/transport/match_count.hpp"
#include "fjm/transport/qos_table.hpp"

namespace fjm::cyclone {

// Optional callbacks, invoked from Cyclone threads (keep them short, do not throw).
struct WriterEvents {
  std::function<void(const transport::MatchedStatus&)> on_matched;
};
struct ReaderEvents {
  std::function<void(const transport::MatchedStatus&)> on_matched;
  std::function<void(const transport::LivelinessStatus&)> on_liveliness_changed;
};

// What the endpoints need to know of a type: its idlc descriptor and the conversions.
struct TypeOps {
  const dds_topic_descriptor_t* desc;
  // Converts *cpp (an fjm::T) and writes it; the DDS return code.
  dds_return_t (*write)(dds_entity_t writer, const void* cpp);
  // Takes every available sample and hands each valid one (as an fjm::T) to `sink`.
  void (*drain)(dds_entity_t reader, const std::function<void(const void*)>& sink);
  // Takes the next valid sample into *cpp; false if none.
  bool (*take_one)(dds_entity_t reader, void* cpp);
};
template <class T>
const TypeOps& type_ops();  // defined for the nine fjm types (endpoints.cpp)

namespace detail {

class WriterBase {
 public:
  WriterBase(Participant& p, const std::string& topic_name, const TypeOps& ops,
             const transport::Qos& qos, WriterEvents events);
  ~WriterBase();
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  bool wait_for_matched(std::chrono::milliseconds timeout, int min_count = 1) const;
  int matched_count() const;
  const std::string& topic_name() const { return topic_name_; }
  dds_entity_t raw() const { return writer_; }

 protected:
  bool write_raw(const void* cpp);

 private:
  static void on_publication_matched(dds_entity_t, dds_publication_matched_status_t, void*);
  static void on_offered_incompatible_qos(dds_entity_t, dds_offered_incompatible_qos_status_t,
                                          void*);
  std::shared_ptr<ParticipantCore> core_;
  const TypeOps& ops_;
  std::string topic_name_;
  WriterEvents events_;
  transport::MatchCount matched_;
  dds_entity_t writer_ = 0;
};

class ReaderBase {
 public:
  using Sink = std::function<void(const void*)>;  // empty: poll with take()
  ReaderBase(Participant& p, const std::string& topic_name, const TypeOps& ops,
             const transport::Qos& qos, ReaderEvents events, Sink sink);
  ~ReaderBase();
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  bool wait_for_matched(std::chrono::milliseconds timeout, int min_count = 1) const;
  int matched_count() const;
  const std::string& topic_name() const { return topic_name_; }
  dds_entity_t raw() const { return reader_; }
  // Samples Cyclone reported lost or rejected (SAMPLE_LOST / SAMPLE_REJECTED status).
  long lost_count() const { return lost_.load(); }
  long rejected_count() const { return rejected_.load(); }

 protected:
  bool take_raw(void* cpp) { return ops_.take_one(reader_, cpp); }

 private:
  static void on_data_available(dds_entity_t, void*);
  static void on_subscription_matched(dds_entity_t, dds_subscription_matched_status_t, void*);
  static void on_liveliness_changed(dds_entity_t, dds_liveliness_changed_status_t, void*);
  static void on_requested_incompatible_qos(dds_entity_t, dds_requested_incompatible_qos_status_t,
                                            void*);
  static void on_sample_lost(dds_entity_t, dds_sample_lost_status_t, void*);
  static void on_sample_rejected(dds_entity_t, dds_sample_rejected_status_t, void*);
  std::atomic<long> lost_{0}, rejected_{0};
  std::shared_ptr<ParticipantCore> core_;
  const TypeOps& ops_;
  std::string topic_name_;
  ReaderEvents events_;
  Sink sink_;
  transport::MatchCount matched_;
  dds_entity_t reader_ = 0;
};

}  // namespace detail

template <class T>
class Writer : public detail::WriterBase {
 public:
  Writer(Participant& p, const std::string& topic_name, const transport::Qos& qos,
         WriterEvents events = {})
      : WriterBase(p, topic_name, type_ops<T>(), qos, std::move(events)) {}
  // False if Cyclone refused the sample (e.g. a full keep-all history past max_blocking_time, or
  // a sequence above its IDL bound).
  bool write(const T& sample) { return write_raw(&sample); }
};

template <class T>
class Reader : public detail::ReaderBase {
 public:
  using Callback = std::function<void(const T&)>;
  Reader(Participant& p, const std::string& topic_name, const transport::Qos& qos,
         Callback on_data = {}, ReaderEvents events = {})
      : ReaderBase(p, topic_name, type_ops<T>(), qos, std::move(events), make_sink(std::move(on_data))) {}
  // Polling: the next valid sample, false if none is available.
  bool take(T& out) { return take_raw(&out); }

 private:
  static Sink make_sink(Callback cb) {
    if (!cb) return {};
    return [cb = std::move(cb)](const void* s) { cb(*static_cast<const T*>(s)); };
  }
};

}  // namespace fjm::cyclone
