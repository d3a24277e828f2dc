// The wire side of the core: learning chunks reassemble bit for bit in any order, duplicates and
// foreign samples are recognised, non-finite numbers are caught, summaries round-trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fjm/protocol/protocol.hpp"

namespace {

namespace proto = fjm::protocol;

fjm::LearningTrajectory synthetic(int n, int k) {
  fjm::LearningTrajectory lt;
  lt.resize(n);
  lt.iteration = k;
  std::mt19937_64 rng(42 + k);
  std::uniform_real_distribution<double> U(-3, 3);
  for (double& v : lt.theta) v = U(rng);
  for (double& v : lt.delta) v = U(rng);
  return lt;
}

TEST(Protocol, ChunksReassembleBitForBitInAnyOrder) {
  const auto lt = synthetic(1234, 5);
  auto chunks = proto::to_chunks("run", lt, 100);
  ASSERT_EQ(chunks.size(), 13u);  // 1235 samples in chunks of 100
  EXPECT_EQ(chunks.back().count(), 35);
  std::mt19937 rng(3);
  std::shuffle(chunks.begin(), chunks.end(), rng);
  proto::ChunkAssembler as("run", 5, 1234);
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_FALSE(as.complete());
    EXPECT_EQ(as.add(chunks[i]), proto::ChunkAssembler::Added::Ok);
  }
  ASSERT_TRUE(as.complete());
  EXPECT_EQ(std::memcmp(as.trajectory().theta.data(), lt.theta.data(), lt.theta.size() * 8), 0);
  EXPECT_EQ(std::memcmp(as.trajectory().delta.data(), lt.delta.data(), lt.delta.size() * 8), 0);
  EXPECT_EQ(fjm::checksum(as.trajectory()), fjm::checksum(lt));
}

TEST(Protocol, DuplicatesForeignAndInvalidChunks) {
  const auto lt = synthetic(99, 2);
  auto chunks = proto::to_chunks("run", lt, 50);
  proto::ChunkAssembler as("run", 2, 99);
  EXPECT_EQ(as.add(chunks[0]), proto::ChunkAssembler::Added::Ok);
  EXPECT_EQ(as.add(chunks[0]), proto::ChunkAssembler::Added::Duplicate);
  EXPECT_EQ(as.received(), 50u);
  auto other_run = chunks[1];
  other_run.run_id("intruder");
  EXPECT_EQ(as.add(other_run), proto::ChunkAssembler::Added::Foreign);
  auto stale = chunks[1];
  stale.iteration(1);
  EXPECT_EQ(as.add(stale), proto::ChunkAssembler::Added::Foreign);
  auto bad = chunks[1];
  bad.delta()[3] = std::nan("");
  std::string why;
  EXPECT_EQ(as.add(bad, &why), proto::ChunkAssembler::Added::Invalid);
  EXPECT_NE(why.find("non-finite"), std::string::npos);
  auto outside = chunks[1];
  outside.first_tick(90);
  EXPECT_EQ(as.add(outside, &why), proto::ChunkAssembler::Added::Invalid);
  EXPECT_FALSE(as.complete());
  EXPECT_EQ(as.add(chunks[1]), proto::ChunkAssembler::Added::Ok);
  EXPECT_TRUE(as.complete());
}

TEST(Protocol, ChecksumSeesEveryBit) {
  auto lt = synthetic(10, 0);
  const auto a = fjm::checksum(lt);
  lt.delta[7] = std::nextafter(lt.delta[7], 10.0);
  EXPECT_NE(fjm::checksum(lt), a);
}

// The conversion is generated from FJM_TRACKING_FIELDS: every field, a distinct value each
// (a NaN and a -0.0 among them), goes to the wire accessor of its name and comes back.
TEST(Protocol, TrackingSampleRoundTripsEveryField) {
  fjm::TrackingSample s;
  double next = 1.5;
  fjm::for_each_tracking_field(s, [&](const char*, auto& v) { v = decltype(v + 0)(next++); });
  s.e1 = -0.0;
  s.lower = std::nan("");
  const fjm::TrackingError e = proto::to_tracking_error("run-7", 4, s);
  EXPECT_EQ(proto::str(e.run_id()), "run-7");
  EXPECT_EQ(e.iteration(), 4);
  EXPECT_EQ(e.tick(), s.tick);
  EXPECT_EQ(e.t(), s.t);
  EXPECT_EQ(e.s(), s.s);
  EXPECT_EQ(e.u_sat(), s.u_sat);
  const fjm::TrackingSample back = proto::from_tracking_error(e);
  int fields = 0;
  std::vector<double> a, b;
  fjm::for_each_tracking_field(s, [&](const char*, auto v) { a.push_back(double(v)); ++fields; });
  fjm::for_each_tracking_field(back, [&](const char*, auto v) { b.push_back(double(v)); });
  EXPECT_EQ(fields, fjm::kTrackingFields);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(std::memcmp(&a[j], &b[j], sizeof(double)), 0) << fjm::kTrackingFieldNames[j];
  }
  EXPECT_TRUE(std::signbit(back.e1));
}

TEST(Protocol, SummaryRoundTripAndFiniteChecks) {
  fjm::IterationFigures f;
  f.iteration = 3;
  f.J = 0.0123;
  f.max_abs_e1_after_Ts = 0.01;
  f.violated = true;
  f.abort_tick = 77;
  f.delta_T = 4.5;
  for (int l = 0; l < fjm::kRules; ++l) f.theta_T[l] = 0.1 * l;
  const auto s = proto::to_summary("r", f, 1000, 1.5);
  EXPECT_TRUE(proto::all_finite(s));
  const auto g = proto::from_summary(s);
  EXPECT_EQ(g.iteration, 3);
  EXPECT_EQ(g.J, f.J);
  EXPECT_EQ(g.abort_tick, 77);
  EXPECT_EQ(g.theta_T, f.theta_T);
  auto bad = s;
  bad.delta_T(INFINITY);
  EXPECT_FALSE(proto::all_finite(bad));

  fjm::PlantState ps;
  ps.x({0, 1, 2, 3});
  EXPECT_TRUE(proto::all_finite(ps));
  ps.x()[2] = std::nan("");
  EXPECT_FALSE(proto::all_finite(ps));
  fjm::ControlCommand c;
  c.u(-INFINITY);
  EXPECT_FALSE(proto::all_finite(c));
}

}  // namespace

// First_tick 2147483647 + count 1 overflowed the range check and indexed
// far outside the buffers (SIGSEGV in fjm-memory and fjm-controller). Every field is checked,
// overflow-safe, before any index or allocation.
namespace malformed {

fjm::LearningChunk good_chunk(int n = 99) {
  return proto::to_chunks("run", synthetic(n, 2), 50)[0];
}

std::string invalid_why(const fjm::LearningChunk& c, int n = 99) {
  proto::ChunkAssembler as("run", 2, n);
  std::string why;
  EXPECT_EQ(as.add(c, &why), proto::ChunkAssembler::Added::Invalid) << "accepted";
  EXPECT_EQ(as.received(), 0u);
  EXPECT_EQ(proto::check_chunk(c, n + 1), why);
  return why;
}

}  // namespace malformed

TEST(Protocol, FirstTickNearIntMaxIsRejectedNotOverflowed) {
  using namespace malformed;
  auto c = good_chunk();
  c.first_tick(2147483647);
  c.count(1);
  c.theta().resize(11);
  c.delta().resize(1);
  EXPECT_NE(invalid_why(c).find("outside"), std::string::npos);
  c.first_tick(2147483647 - 10);
  c.count(50);
  c.theta().resize(550);
  c.delta().resize(50);
  EXPECT_NE(invalid_why(c).find("outside"), std::string::npos);
  c.first_tick(99);  // the last tick is 99 (n = 99): [99, +1) fits, [99, +2) does not
  c.count(2);
  c.theta().resize(22);
  c.delta().resize(2);
  EXPECT_NE(invalid_why(c).find("outside"), std::string::npos);
}

TEST(Protocol, EveryMalformedFieldIsRejected) {
  using namespace malformed;
  const auto ok = good_chunk();
  EXPECT_EQ(proto::check_chunk(ok, 100), "");
  auto c = ok;
  c.first_tick(-1);
  EXPECT_NE(invalid_why(c).find("outside"), std::string::npos);
  c = ok;
  c.first_tick(-2147483647 - 1);
  EXPECT_NE(invalid_why(c).find("outside"), std::string::npos);
  c = ok;
  c.count(0);
  EXPECT_NE(invalid_why(c).find("count"), std::string::npos);
  c = ok;
  c.count(-5);
  EXPECT_NE(invalid_why(c).find("count"), std::string::npos);
  c = ok;
  c.count(-2147483647 - 1);
  EXPECT_NE(invalid_why(c).find("count"), std::string::npos);
  c = ok;
  c.count(2147483647);
  EXPECT_NE(invalid_why(c).find("count"), std::string::npos);
  c = ok;
  c.total_ticks(-1);
  EXPECT_NE(invalid_why(c).find("total_ticks"), std::string::npos);
  c = ok;
  c.total_ticks(2147483647);
  EXPECT_NE(invalid_why(c).find("total_ticks"), std::string::npos);
  c = ok;
  c.total_ticks(99);  // the run has n + 1 = 100
  EXPECT_NE(invalid_why(c).find("total_ticks"), std::string::npos);
  c = ok;
  c.theta().pop_back();  // theta size != count * 11
  EXPECT_NE(invalid_why(c).find("theta"), std::string::npos);
  c = ok;
  c.theta().push_back(0.0);
  EXPECT_NE(invalid_why(c).find("theta"), std::string::npos);
  c = ok;
  c.delta().pop_back();  // delta size != count
  EXPECT_NE(invalid_why(c).find("delta"), std::string::npos);
  c = ok;
  c.count(49);  // count disagrees with both sequences
  EXPECT_NE(invalid_why(c).find("theta"), std::string::npos);
  c = ok;
  c.theta()[7] = std::numeric_limits<double>::infinity();
  EXPECT_NE(invalid_why(c).find("non-finite"), std::string::npos);
}

TEST(Protocol, ChunkBoundIsKChunkTicks) {
  // A chunk carries at most kChunkTicks ticks (the IDL bounds: theta <= 5500, delta <= 500).
  static_assert(proto::kChunkTicks == 500, "fjm.idl bounds theta by 5500 and delta by 500");
  static_assert(proto::kChunkTheta == 5500 && proto::kChunkDelta == 500, "");
  const auto lt = synthetic(1200, 2);
  auto big = proto::to_chunks("run", lt, 501)[0];
  std::string why = proto::check_chunk(big, 1201);
  EXPECT_NE(why.find("count 501 above the chunk bound 500"), std::string::npos) << why;
  proto::ChunkAssembler as("run", 2, 1200);
  EXPECT_EQ(as.add(big), proto::ChunkAssembler::Added::Invalid);
  for (const auto& c : proto::to_chunks("run", lt)) EXPECT_EQ(as.add(c), proto::ChunkAssembler::Added::Ok);
  EXPECT_TRUE(as.complete());
}

TEST(Protocol, RandomFieldsNeverCrashTheAssembler) {
  std::mt19937 rng(10);
  const int edges[] = {0, 1, -1, 49, 50, 51, 99, 100, 101, 500, 501, 2147483647, -2147483647 - 1,
                       2147483647 - 49, 1 << 30};
  std::uniform_int_distribution<int> pick(0, int(std::size(edges)) - 1);
  proto::ChunkAssembler as("run", 2, 99);
  for (int trial = 0; trial < 20000; ++trial) {
    auto c = malformed::good_chunk();
    c.first_tick(edges[pick(rng)]);
    c.count(edges[pick(rng)]);
    if (trial % 3 == 0) c.total_ticks(edges[pick(rng)]);
    const int rows = std::min(edges[pick(rng)] & 1023, 600);
    if (trial % 2 == 0) {
      c.theta().resize(std::size_t(rows) * 11);
      c.delta().resize(std::size_t(rows));
    }
    as.add(c);
  }
  EXPECT_LE(as.received(), 100u);
}
