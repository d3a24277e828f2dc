// A fixed histogram of latencies in 1 us bins (0 .. kBins-1 us, the rest in the last bin, the
// exact maximum kept): add() neither allocates nor locks, for the realtime tick path.
// PlantNode (realtime) fills one with the command latency: the time from a period's start (the
// state's time stamp, taken before the RK4 step and the write of state(i)) to the arrival of
// command(i) in the plant's listener.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <ostream>

namespace fjm::nodes {

class LatencyHistogram {
 public:
  static constexpr int kBins = 5000;  // 1 us each: 0 .. 4999 us; the last bin holds the rest

  void add(std::int64_t ns) {
    const std::int64_t us = std::max<std::int64_t>(ns, 0) / 1000;
    ++bins_[std::size_t(std::min<std::int64_t>(us, kBins - 1))];
    ++count_;
    max_ns_ = std::max(max_ns_, ns);
  }
  void clear() { *this = LatencyHistogram{}; }
  void merge(const LatencyHistogram& o) {
    for (int i = 0; i < kBins; ++i) bins_[std::size_t(i)] += o.bins_[std::size_t(i)];
    count_ += o.count_;
    max_ns_ = std::max(max_ns_, o.max_ns_);
  }
  std::int64_t count() const { return count_; }
  double max_us() const { return double(max_ns_) / 1e3; }
  // The q-quantile (0 < q <= 1) in us: the upper edge of the bin that holds it (-1: empty).
  double quantile_us(double q) const {
    if (count_ == 0) return -1;
    const auto want = std::int64_t(q * double(count_) + 0.999999);
    std::int64_t seen = 0;
    for (int i = 0; i < kBins - 1; ++i) {
      seen += bins_[std::size_t(i)];
      if (seen >= std::max<std::int64_t>(want, 1)) return std::min(double(i + 1), max_us());
    }
    return max_us();  // in the last bin
  }
  std::int64_t bin(int us) const { return bins_[std::size_t(us)]; }
  // "us count" lines of the nonzero bins (for gnuplot).
  void write(std::ostream& os) const {
    for (int i = 0; i < kBins; ++i)
      if (bins_[std::size_t(i)]) os << i << ' ' << bins_[std::size_t(i)] << '\n';
  }

 private:
  std::array<std::int64_t, kBins> bins_{};
  std::int64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace fjm::nodes
