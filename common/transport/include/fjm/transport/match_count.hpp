// The matched-peer count of a reader or writer, set from the vendor's listener and waited on by
// other threads (both vendors' endpoints use it). No DDS.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace fjm::transport {

class MatchCount {
 public:
  void set(int n) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      n_ = n;
    }
    cv_.notify_all();
  }
  int get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return n_;
  }
  // Blocks until at least `min_count` peers are matched; false on timeout.
  bool wait(std::chrono::milliseconds timeout, int min_count) const {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return n_ >= min_count; });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  int n_ = 0;
};

}  // namespace fjm::transport
