// The DDS implementation of the node port (fjm/nodes/port.hpp): DdsOutbox (an Outbox over a Fast
// DDS writer), Deferred (an outbox written outside the node's mutex: for bulk samples; the
// vendor-neutral DeferredOutbox<T> of fjm/app/backend.hpp), DdsInbox (a Link over a Fast DDS reader whose listener hands every sample to a callback), and
// NodeDriver, which serialises every call into a node under one mutex and runs its timer loop.
// The service programs use them through fjm/app/backend.hpp (Outbox<T>, Inbox<T>, DeferredOutbox<T>
// on Fast DDS or Cyclone DDS), plus flags.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "fjm/nodes/port.hpp"
#include "fjm/core/scenario.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"

namespace fjm::app {

// An outgoing topic: publish() is Writer::write, matched() the writer's matched readers.
template <class T, class PubSub>
class DdsOutbox : public nodes::Outbox<T> {
 public:
  DdsOutbox(transport::Participant& p, const std::string& topic, const transport::Qos& qos,
            transport::WriterEvents events = {})
      : writer_(p, topic, qos, std::move(events)) {}
  // With the topic's QoS (transport::qos_for_topic).
  DdsOutbox(transport::Participant& p, const std::string& topic)
      : DdsOutbox(p, topic, transport::qos_for_topic(topic)) {}
  bool publish(const T& sample) override { return writer_.write(sample); }
  int matched() const override { return writer_.matched_count(); }
  transport::Writer<T, PubSub>& writer() { return writer_; }

 private:
  transport::Writer<T, PubSub> writer_;
};

// An incoming topic: every valid sample goes to on_data from the reader's listener (a Fast DDS
// thread); matched() is the reader's matched writers.
template <class T, class PubSub>
class DdsInbox : public nodes::Link {
 public:
  DdsInbox(transport::Participant& p, const std::string& topic, const transport::Qos& qos,
           std::function<void(const T&)> on_data, transport::ReaderEvents events = {})
      : reader_(p, topic, qos, std::move(on_data), std::move(events)) {}
  // With the topic's QoS (transport::qos_for_topic).
  DdsInbox(transport::Participant& p, const std::string& topic, std::function<void(const T&)> on_data)
      : DdsInbox(p, topic, transport::qos_for_topic(topic), std::move(on_data)) {}
  int matched() const override { return reader_.matched_count(); }
  transport::Reader<T, PubSub>& reader() { return reader_; }

 private:
  transport::Reader<T, PubSub> reader_;
};

// An outgoing topic whose samples are written after the node's mutex is released: publish()
// (under the mutex) queues a copy; NodeDriver::run writes the queue outside the mutex. For the
// bulk topics (the summary and the learning chunks of a commit): a keep-all writer may block there
// until the readers acknowledge, and those acknowledgements come through the receive thread that
// may be waiting for the node's mutex in a listener meanwhile.
class Deferred {
 public:
  virtual ~Deferred() = default;
  virtual void stage() = 0;  // under the node's mutex: take the queued samples
  virtual void send() = 0;   // outside it: write them
};

// Owns the one mutex of a node: listeners call the node through call(); run() is the timer loop.
// Node: on_timer(TimePoint), has_pending_work(). The readers are created before the node (the
// node holds their links): a sample that comes before attach() (or after the Attached guard is
// gone) is dropped (nothing is sent to a node before it has said anything itself).
template <class Node>
class NodeDriver {
 public:
  explicit NodeDriver(std::vector<Deferred*> deferred = {}) : deferred_(std::move(deferred)) {}
  class Attached {
   public:
    explicit Attached(NodeDriver& d) : d_(d) {}
    ~Attached() {
      std::lock_guard<std::mutex> lk(d_.m_);
      d_.node_ = nullptr;
    }
    Attached(const Attached&) = delete;
    Attached& operator=(const Attached&) = delete;

   private:
    NodeDriver& d_;
  };
  // Listeners reach the node until the returned guard is destroyed (declare it after the node).
  [[nodiscard]] std::unique_ptr<Attached> attach(Node& node) {
    std::lock_guard<std::mutex> lk(m_);
    node_ = &node;
    return std::make_unique<Attached>(*this);
  }
  // From a listener (or any thread): f(node, now) under the mutex; the timer loop is woken at
  // once when the node then has pending work (not on every sample: the per-tick path stays lean).
  template <class F>
  void call(F&& f) {
    bool wake;
    {
      std::lock_guard<std::mutex> lk(m_);
      if (!node_) return;
      f(*node_, nodes::Clock::now());
      wake = node_->has_pending_work();
    }
    if (wake) cv_.notify_one();
  }
  // A reader callback: the sample to node.*event(sample, now).
  template <class T, class E>
  std::function<void(const T&)> to(E event) {
    return [this, event](const T& s) {
      call([&](Node& n, nodes::TimePoint now) { (n.*event)(s, now); });
    };
  }

  // Calls on_timer every `period`, and at once when the node has pending work, until done(node)
  // is true. after(node) runs after every on_timer, under the mutex (e.g. to print the results
  // the node queued); then the deferred outboxes are written outside it. The node must be
  // attached.
  void run(std::chrono::milliseconds period, const std::function<bool(Node&)>& done,
           const std::function<void(Node&)>& after = {}) {
    for (;;) {
      bool end;
      {
        std::unique_lock<std::mutex> lk(m_);
        cv_.wait_for(lk, period, [&] { return node_->has_pending_work(); });
        node_->on_timer(nodes::Clock::now());
        if (after) after(*node_);
        end = done(*node_);
        for (Deferred* d : deferred_) d->stage();
      }
      for (Deferred* d : deferred_) d->send();
      if (end) return;
    }
  }

 private:
  std::vector<Deferred*> deferred_;  // outboxes whose samples run() writes outside the mutex
  Node* node_ = nullptr;
  std::mutex m_;
  std::condition_variable cv_;
};

// The scenario of a service: a file that cannot be read or is not a valid scenario is a usage
// error (fjm::ExitError with kExitUsage, exit code 2).
Scenario load_scenario(const std::string& path);

}  // namespace fjm::app
