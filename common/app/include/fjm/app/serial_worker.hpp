// fjm::app::SerialWorker<Event>: one worker thread that handles queued events one at a time, in
// arrival order, plus timer deadlines. The wiring of a service node: DDS listeners only push()
// (a listener never waits, not even for a commit), the worker calls the node, so the node (not
// thread-safe, never waits) is only ever called from one thread.
//
// The loop: wait for an event, a wake(), stop(), or the handlers' next deadline; handle at most
// one event, then call the timer handler (after every event, at the deadline, on wake()). At
// stop(): no new events, the queued ones are still handled, then finish(now) once, then the
// thread ends. A handler's exception is logged (spdlog) and the loop goes on.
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
  };

  explicit SerialWorker(Handlers h) : h_(std::move(h)) {}
  ~SerialWorker() { stop(); }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  void start() { thread_ = std::thread([this] { run(); }); }

  // Any thread (a DDS listener): queues the event; ignored once stop() was called.
  void push(Event ev) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
      queue_.push_back(std::move(ev));
    }
    cv_.notify_one();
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
          ev = std::move(queue_.front());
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

  Handlers h_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> queue_;
  bool stopping_ = false;
  bool woken_ = false;
  std::thread thread_;
};

}  // namespace fjm::app
