// Test doubles of the node port (port.hpp): outboxes that record what a node publishes, links
// with a settable matched count, and a manual clock. For unit tests and fuzz targets: no DDS,
// no process, no sleeping.
#pragma once

#include <vector>

#include "fjm/nodes/port.hpp"

namespace fjm::nodes::testing {

class FakeLink : public Link {
 public:
  int matched() const override { return matched_; }
  int matched_ = 1;
};

template <class T>
class FakeOutbox : public Outbox<T> {
 public:
  bool publish(const T& sample) override {
    if (fail_) return false;
    sent_.push_back(sample);
    return true;
  }
  int matched() const override { return matched_; }
  // Returns and forgets what was published so far.
  std::vector<T> take() {
    std::vector<T> out;
    out.swap(sent_);
    return out;
  }
  std::vector<T> sent_;
  int matched_ = 1;
  bool fail_ = false;  // publish() returns false and records nothing
};

// A clock the test moves by hand.
struct ManualClock {
  TimePoint now{std::chrono::seconds(1000)};
  TimePoint advance(std::chrono::milliseconds d) { return now += d; }
};

}  // namespace fjm::nodes::testing
