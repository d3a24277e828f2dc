// fjm::app::SerialWorker<Event>: one worker thread that handles queued events one at a time, in
// arrival order, plus timer deadlines. The wiring of a service node: DDS listeners only push()
// (a listener never waits, not even for a commit), the worker calls the node, so the node (not
// thread-safe, never waits) is only ever called from one thread.
//
// The loop: wait for an event, a wake(), stop(), or the handlers' next deadline; handle at most
// one event, then call the timer handler (after every event, at the deadline, on wake()). At
// stop(): no new events, the queued ones are still handled, then finish(now) once, then the
// thread ends. A handler's exception is logged (spdlog) and the loop goes on.
//
// Bounded: at most Limits::max_events queued events and Limits::max_bytes of their size (the
// optional Handlers::size of an event, e.g. a learning chunk's payload). An event pushed beyond
// either is dropped and counted (dropped()); the first drop is logged once (warn), the total
// stays readable. The limits are far above what a correct run queues (the worker keeps up with
// the samples of an iteration; only a flood, or a worker held up, fills the queue).
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace fjm::app {

template <class Event>
class SerialWorker {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;

  struct Handlers {
    std::function<void(Event&, TimePoint now)> event;
    std::function<void(TimePoint now)> timer;                  // optional
    std::function<std::optional<TimePoint>()> next_deadline;  // optional; nullopt: none
    std::function<void(TimePoint now)> finish;                 // optional; once, at stop()
    std::function<std::size_t(const Event&)> size;             // optional; bytes of an event
  };
  struct Limits {
    std::size_t max_events = 100000;
    std::size_t max_bytes = std::size_t(64) << 20;  // 64 MiB
  };

  explicit SerialWorker(Handlers h) : SerialWorker(std::move(h), Limits{}) {}
  SerialWorker(Handlers h, Limits limits) : h_(std::move(h)), limits_(limits) {}
  ~SerialWorker() { stop(); }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  void start() { thread_ = std::thread([this] { run(); }); }

  // Any thread (a DDS listener): queues the event; ignored once stop() was called. False (and
  // counted) when the queue is full.
  bool push(Event ev) {
    const std::size_t bytes = h_.size ? h_.size(ev) : 0;
    bool dropped = false, first_drop = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return true;
      if (queue_.size() >= limits_.max_events || queued_bytes_ + bytes > limits_.max_bytes) {
        dropped = true;
        first_drop = dropped_++ == 0;
      } else {
        queue_.push_back(Item{std::move(ev), bytes});
        queued_bytes_ += bytes;
      }
    }
    if (first_drop)
      spdlog::warn("the worker's queue is full ({} events or {} bytes at most): dropping samples "
                   "(counted in the totals; logged once)",
                   limits_.max_events, limits_.max_bytes);
    if (dropped) return false;
    cv_.notify_one();
    return true;
  }

  // Events dropped because the queue was full.
  std::size_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

  // Any thread: the timer handler runs soon (e.g. a reader matched).
  void wake() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    cv_.notify_one();
  }

  // Handles what is queued, then finish(now); returns when the thread has ended. Idempotent.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

  std::size_t queued() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }

 private:
  template <class F>
  static void guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
    } catch (...) {
      spdlog::error("unknown exception in the worker");
    }
  }

  void run() {
    for (;;) {
      std::optional<TimePoint> deadline;
      if (h_.next_deadline) guarded([&] { deadline = h_.next_deadline(); });
      std::optional<Event> ev;
      bool done = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        auto ready = [&] { return stopping_ || woken_ || !queue_.empty(); };
        if (deadline)
          cv_.wait_until(lock, *deadline, ready);
        else
          cv_.wait(lock, ready);
        woken_ = false;
        if (!queue_.empty()) {
          ev = std::move(queue_.front().event);
          queued_bytes_ -= queue_.front().bytes;
          queue_.pop_front();
        } else {
          done = stopping_;
        }
      }
      const TimePoint now = Clock::now();
      if (ev) guarded([&] { h_.event(*ev, now); });
      if (h_.timer) guarded([&] { h_.timer(now); });
      if (done) {
        if (h_.finish) guarded([&] { h_.finish(Clock::now()); });
        return;
      }
    }
  }

  struct Item {
    Event event;
    std::size_t bytes;
  };
  Handlers h_;
  Limits limits_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::size_t queued_bytes_ = 0;
  std::size_t dropped_ = 0;
  bool stopping_ = false;
  bool woken_ = false;
  std::thread thread_;
};

}  // namespace fjm::app
