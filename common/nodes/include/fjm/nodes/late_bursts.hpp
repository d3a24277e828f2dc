// The late periods of one realtime trial as bursts of consecutive ticks, kept without allocation
// (the plant's period thread adds to it): how many bursts, the longest, and the first kKept of
// them (first tick, length) for the trial's summary line. A burst of many periods is a stall (of
// the machine, or of the controller); single late periods are wake-up jitter.
#pragma once

#include <algorithm>
#include <array>
#include <string>

namespace fjm::nodes {

class LateBursts {
 public:
  static constexpr int kKept = 8;
  struct Burst {
    int first = 0;   // the tick of its first late command
    int periods = 0;
  };

  void clear() { *this = LateBursts{}; }
  // The command of `tick` was late; ticks come in increasing order.
  void add(int tick) {
    if (bursts_ > 0 && tick == last_ + 1) {
      ++current_;
      if (bursts_ <= kKept) kept_[std::size_t(bursts_ - 1)].periods = current_;
    } else {
      ++bursts_;
      current_ = 1;
      if (bursts_ <= kKept) kept_[std::size_t(bursts_ - 1)] = {tick, 1};
    }
    longest_ = std::max(longest_, current_);
    last_ = tick;
  }
  long bursts() const { return bursts_; }
  int longest() const { return longest_; }
  int kept() const { return int(std::min<long>(bursts_, kKept)); }
  const Burst& burst(int i) const { return kept_[std::size_t(i)]; }
  // "812-815, 2561, 4096-4100, ..." (the kept bursts; "..." when there were more); "" if none.
  std::string ticks_text() const {
    std::string s;
    for (int i = 0; i < kept(); ++i) {
      const Burst& b = kept_[std::size_t(i)];
      if (i) s += ", ";
      s += std::to_string(b.first);
      if (b.periods > 1) s += "-" + std::to_string(b.first + b.periods - 1);
    }
    if (bursts_ > kKept) s += ", ...";
    return s;
  }

 private:
  std::array<Burst, kKept> kept_{};
  long bursts_ = 0;
  int longest_ = 0, current_ = 0, last_ = -2;
};

}  // namespace fjm::nodes
