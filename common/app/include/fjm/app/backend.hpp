// The vendor-neutral DDS facade of the service programs: a Backend (one participant of Fast DDS
// or Cyclone DDS, chosen by --dds / $FJM_DDS) and the node port over it: Outbox<T> (a writer),
// Inbox<T> (a reader whose listener hands every sample to a callback, from the vendor's thread),
// DeferredOutbox<T> (an outbox written outside the node's mutex, fjm/app/dds_ports.hpp: Deferred).
// Both vendors apply the one QoS table (fjm/transport/qos_table.hpp) and report the same
// neutral statuses; the samples are the C++ wire types (fjm::PlantState, ...) on both.
// Instantiated for the nine types of idl/fjm.idl (backend.cpp).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "fjm/app/app.hpp"
#include "fjm/app/dds_ports.hpp"  // NodeDriver, Deferred, load_scenario
#include "fjm/nodes/port.hpp"
#include "fjm/transport/qos_table.hpp"

namespace fjm::app {

using transport::LivelinessStatus;
using transport::MatchedStatus;

// Optional callbacks, invoked from the vendor's threads (keep them short, do not throw).
struct OutboxEvents {
  std::function<void(const MatchedStatus&)> on_matched;
};
struct InboxEvents {
  std::function<void(const MatchedStatus&)> on_matched;
  std::function<void(const LivelinessStatus&)> on_liveliness_changed;
};

// One participant of the vendor the common options chose (make_backend, fjm/app/app.hpp).
class Backend {
 public:
  struct Impl;
  explicit Backend(std::unique_ptr<Impl> impl);
  ~Backend();
  Backend(Backend&&) noexcept;
  Backend& operator=(Backend&&) noexcept;

  Dds vendor() const;
  int domain_id() const;
  // Secured (Fast DDS): when the peer longest discovered and neither authenticated nor refused
  // since was discovered (fjm/transport/handshake_watch.hpp); none otherwise (Cyclone: the
  // services do not secure it).
  std::optional<nodes::TimePoint> oldest_pending_handshake() const;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The node port of a Backend's handshakes (ControllerNode::watch_handshakes).
class BackendHandshakes : public nodes::Handshakes {
 public:
  explicit BackendHandshakes(const Backend& b) : b_(b) {}
  std::optional<nodes::TimePoint> oldest_pending() const override { return b_.oldest_pending_handshake(); }

 private:
  const Backend& b_;
};

// With --dds fastdds: make_participant's participant (profile, security, ...); with cyclonedds:
// a Cyclone participant with the configuration of resolve_cyclone_config (DDS-Security is
// refused there: ExitError kExitUsage, one sentence).
Backend make_backend(const CommonOptions& o, const std::string& name);

template <class T>
class Outbox : public nodes::Outbox<T> {
 public:
  Outbox(Backend& b, const std::string& topic, const transport::Qos& qos, OutboxEvents events = {});
  // With the topic's QoS (transport::qos_for_topic).
  Outbox(Backend& b, const std::string& topic) : Outbox(b, topic, transport::qos_for_topic(topic)) {}
  bool publish(const T& sample) override { return impl_->publish(sample); }
  int matched() const override { return impl_->matched(); }
  const std::string& topic_name() const { return topic_; }

 private:
  std::string topic_;
  std::unique_ptr<nodes::Outbox<T>> impl_;
};

template <class T>
class Inbox : public nodes::Link {
 public:
  using Callback = std::function<void(const T&)>;
  Inbox(Backend& b, const std::string& topic, const transport::Qos& qos, Callback on_data,
        InboxEvents events = {});
  // With the topic's QoS (transport::qos_for_topic).
  Inbox(Backend& b, const std::string& topic, Callback on_data)
      : Inbox(b, topic, transport::qos_for_topic(topic), std::move(on_data)) {}
  int matched() const override { return impl_->matched(); }

 private:
  std::unique_ptr<nodes::Link> impl_;
};

// An outgoing topic whose samples are written after the node's mutex is released: publish()
// (under the mutex) queues a copy; NodeDriver::run writes the queue outside the mutex. For the
// bulk topics (the summary and the learning chunks of a commit): a keep-all writer may block there
// until the readers acknowledge, and those acknowledgements come through the receive thread that
// may be waiting for the node's mutex in a listener meanwhile.
template <class T>
class DeferredOutbox : public nodes::Outbox<T>, public Deferred {
 public:
  DeferredOutbox(Backend& b, const std::string& topic) : out_(b, topic) {}
  bool publish(const T& sample) override {
    queued_.push_back(sample);
    return true;
  }
  int matched() const override { return out_.matched(); }
  void stage() override { staged_.swap(queued_); }
  void send() override {
    for (const T& s : staged_)
      if (!out_.publish(s)) spdlog::warn("a sample on {} was not written", out_.topic_name());
    staged_.clear();
  }

 private:
  Outbox<T> out_;
  std::vector<T> queued_, staged_;
};

}  // namespace fjm::app
