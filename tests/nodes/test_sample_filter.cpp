// The one sample filter of every node: counts per reason, the shared checks, the summary line.
#include <gtest/gtest.h>

#include "fjm/nodes/sample_filter.hpp"

namespace fjm::nodes {
namespace {

TEST(SampleFilter, SharedChecksCountEachReason) {
  SampleFilter f;
  EXPECT_TRUE(f.same_run("a", "a"));
  EXPECT_FALSE(f.same_run("b", "a"));
  EXPECT_TRUE(f.finite(true, "a", "state"));
  EXPECT_FALSE(f.finite(false, "a", "state"));
  EXPECT_TRUE(f.active_trial(true, 3, 7, 3, 7, "a"));
  EXPECT_FALSE(f.active_trial(false, 3, 7, 3, 7, "a"));  // no trial active
  EXPECT_FALSE(f.active_trial(true, 2, 7, 3, 7, "a"));   // another iteration
  EXPECT_FALSE(f.active_trial(true, 3, 8, 3, 7, "a"));   // another attempt
  EXPECT_TRUE(f.in_order(5, 5, "a"));
  EXPECT_FALSE(f.in_order(6, 5, "a"));
  EXPECT_EQ(f.count(Reject::ForeignRun), 1);
  EXPECT_EQ(f.count(Reject::NonFinite), 1);
  EXPECT_EQ(f.count(Reject::Stale), 3);
  EXPECT_EQ(f.count(Reject::OutOfOrder), 1);
  EXPECT_EQ(f.total(), 6);
  EXPECT_EQ(f.summary(), "1 of other runs, 3 stale, 1 out of order, 1 non-finite");
}

TEST(SampleFilter, SummaryAddsOtherReasonsOnlyWhenSeen) {
  SampleFilter f;
  EXPECT_EQ(f.summary(), "0 of other runs, 0 stale, 0 out of order, 0 non-finite");
  f.reject(Reject::Duplicate, "r", "chunk at tick 0");
  f.reject(Reject::Duplicate, "r", "chunk at tick 0");
  f.reject(Reject::Malformed, "r");
  EXPECT_EQ(f.count(Reject::Duplicate), 2);
  EXPECT_EQ(f.summary(),
            "0 of other runs, 0 stale, 0 out of order, 0 non-finite, 1 malformed, 2 duplicate");
}

}  // namespace
}  // namespace fjm::nodes
