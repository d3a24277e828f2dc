// The realtime tick path: PlantNode's command latency histogram (the time from a period's start to
// the arrival of its command), and no heap allocation per tick in PlantNode::on_period /
// on_command (realtime) nor in ControllerNode::on_state (the controller's answer), counted by a
// replaced global operator new in this test binary. No DDS, no process.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/latency_histogram.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/scenario_io/scenario_io.hpp"

// --- a counting allocator (the whole binary; counts only while g_counting on this thread) ------
namespace {
thread_local bool g_counting = false;
thread_local long g_allocs = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): otherwise the runtime's
// (or ASan's) nothrow new would pair with the free() above (ASan: alloc-dealloc-mismatch).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting) ++g_allocs;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace fjm::nodes {
namespace {

using namespace std::chrono_literals;
using testing::ManualClock;

// Counts the heap allocations of f() on this thread.
template <class F>
long allocations(F&& f) {
  g_allocs = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocs;
}

// An outbox that keeps only the last sample (a recording one would allocate itself).
template <class T>
struct LastOutbox : Outbox<T> {
  bool publish(const T& s) override {
    last = s;
    ++n;
    return true;
  }
  int matched() const override { return 1; }
  T last{};
  long n = 0;
};

struct Matched : Link {
  int matched() const override { return 1; }
};

Scenario short_m1() { return load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml"); }

TEST(RealtimePath, TheCounterCountsAllocations) {
  EXPECT_EQ(allocations([] {}), 0);
  EXPECT_EQ(allocations([] { std::string s(100, 'x'); (void)s; }), 1);
  EXPECT_GE(allocations([] { std::vector<int> v; for (int i = 0; i < 100; ++i) v.push_back(i); }), 2);
}

TEST(LateBursts, ConsecutiveTicksFormOneBurstAndTheFirstOnesAreKept) {
  LateBursts b;
  EXPECT_EQ(b.bursts(), 0);
  EXPECT_EQ(b.ticks_text(), "");
  EXPECT_EQ(late_bursts_text(b), "");
  for (int t : {0, 5, 6, 7, 9}) b.add(t);
  EXPECT_EQ(b.bursts(), 3);
  EXPECT_EQ(b.longest(), 3);
  ASSERT_EQ(b.kept(), 3);
  EXPECT_EQ(b.burst(1).first, 5);
  EXPECT_EQ(b.burst(1).periods, 3);
  EXPECT_EQ(b.ticks_text(), "0, 5-7, 9");
  EXPECT_EQ(late_bursts_text(b), "; late in 3 bursts (longest 3 periods): ticks 0, 5-7, 9");
  // Beyond kKept bursts: counted, the longest still followed, the text ends in "...".
  for (int k = 0; k < LateBursts::kKept; ++k) b.add(100 + 10 * k);
  for (int t = 1000; t < 1010; ++t) b.add(t);  // a burst of 10, not kept
  EXPECT_EQ(b.bursts(), 3 + LateBursts::kKept + 1);
  EXPECT_EQ(b.longest(), 10);
  EXPECT_EQ(b.kept(), LateBursts::kKept);
  EXPECT_EQ(b.burst(LateBursts::kKept - 1).first, 100 + 10 * (LateBursts::kKept - 4));
  EXPECT_NE(b.ticks_text().find(", ..."), std::string::npos);
  EXPECT_EQ(allocations([&] { b.add(2000); b.add(2001); }), 0);  // the period thread's part
  b.clear();
  b.add(3);
  EXPECT_EQ(late_bursts_text(b), "; late in 1 burst (longest 1 period): ticks 3");
}

TEST(LatencyHistogram, QuantilesAndMaximum) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantile_us(0.5), -1);
  for (int i = 0; i < 1000; ++i) h.add(40'300);  // 40.3 us: bin 40
  h.add(9'000'000);                              // 9 ms: the last bin, the exact maximum kept
  EXPECT_EQ(h.count(), 1001);
  EXPECT_EQ(h.bin(40), 1000);
  EXPECT_EQ(h.bin(LatencyHistogram::kBins - 1), 1);
  EXPECT_DOUBLE_EQ(h.quantile_us(0.5), 41);    // the upper edge of bin 40
  EXPECT_DOUBLE_EQ(h.quantile_us(0.999), 41);  // 999.999 of 1001 samples are <= 41 us
  EXPECT_DOUBLE_EQ(h.quantile_us(1.0), 9000);
  EXPECT_DOUBLE_EQ(h.max_us(), 9000);
  LatencyHistogram g;
  g.add(-5);  // a clock step backwards lands in bin 0
  g.merge(h);
  EXPECT_EQ(g.count(), 1002);
  EXPECT_EQ(g.bin(0), 1);
  g.clear();
  EXPECT_EQ(g.count(), 0);
}

PlantConfig realtime_config() {
  PlantConfig c;
  c.run_id = "a-run-id-longer-than-sso";  // > 15 characters: a std::string copy would allocate
  c.realtime = true;
  return c;
}

ControlCommand command(const PlantState& s, double u) {
  ControlCommand c;
  c.run_id(s.run_id());
  c.iteration(s.iteration());
  c.attempt(s.attempt());
  c.tick(s.tick());
  c.u(u);
  return c;
}

TrialCommand start(const Scenario& sc, const std::string& run) {
  TrialCommand t;
  t.run_id(run);
  t.iteration(0);
  t.attempt(9);
  t.command(TRIAL_START);
  t.n_ticks(sc.timing.ticks());
  t.dt(sc.timing.dt);
  return t;
}

TEST(RealtimePath, PlantMeasuresTheCommandLatencyFromThePeriodStart) {
  const Scenario sc = short_m1();
  LastOutbox<PlantState> out;
  PlantNode node(sc, realtime_config(), out);
  ManualClock clock;
  node.on_trial(start(sc, "a-run-id-longer-than-sso"), clock.now);  // state(0) at t0
  node.on_command(command(out.last, 0.1), clock.now + 30us);  // 30 us after it
  ASSERT_TRUE(node.on_period(clock.advance(1ms)));                          // state(1)
  const PlantState s1 = out.last;
  ASSERT_TRUE(node.on_period(clock.advance(1ms)));  // state(2): command(1) not there: late
  node.on_command(command(s1, 0.2), clock.now + 70us);  // command(1), 1.07 ms after state(1)
  EXPECT_EQ(node.late(), 1);
  // command(2) arrives after period 3 was due, but before the delayed period ran: late too.
  const PlantState s2 = out.last;
  const TimePoint due3 = clock.advance(1ms);
  node.on_command(command(s2, 0.3), due3 + 10us);
  ASSERT_TRUE(node.on_period(due3 + 600us, due3));
  EXPECT_EQ(node.late(), 2);
  EXPECT_EQ(node.late_starts(), 1);  // 0.6 ms after it was due: over dt / 2 = 0.1 ms
  const PlantState s3 = out.last;
  node.on_command(command(s3, 0.3), due3 + 900us);  // before period 4 (due3 + 1 ms): on time
  ASSERT_TRUE(node.on_period(due3 + 1ms + 20us, due3 + 1ms));
  EXPECT_EQ(node.late(), 2);
  EXPECT_EQ(node.late_starts(), 1);
  const LatencyHistogram& h = node.latency();
  ASSERT_EQ(h.count(), 4);
  EXPECT_EQ(h.bin(30), 1);
  EXPECT_EQ(h.bin(1070), 1);
  EXPECT_EQ(h.bin(1010), 1);  // from period 2's start (due3 - 1 ms)
  EXPECT_EQ(h.bin(300), 1);   // from period 3's actual start (due3 + 0.6 ms)
  EXPECT_DOUBLE_EQ(h.max_us(), 1070);
  // A new trial starts a new histogram; the finished ones are summed in latency_total.
  node.on_trial(start(sc, "a-run-id-longer-than-sso"), clock.advance(1ms));
  EXPECT_EQ(node.latency().count(), 0);
}

TEST(RealtimePath, PlantTickAllocatesNothing) {
  const Scenario sc = short_m1();
  LastOutbox<PlantState> out;
  PlantNode node(sc, realtime_config(), out);
  ManualClock clock;
  node.on_trial(start(sc, "a-run-id-longer-than-sso"), clock.now);
  const int n = sc.timing.ticks();
  long allocs = 0;
  for (int i = 0; i < n - 1; ++i) {  // the last period ends the trial (and logs): not counted
    const ControlCommand c = command(out.last, 0.01 * (i % 7));
    allocs += allocations([&] {
      node.on_command(c, clock.now + 40us);
      ASSERT_TRUE(node.on_period(clock.advance(1ms)));
    });
  }
  EXPECT_EQ(node.late(), 0);
  EXPECT_EQ(node.latency().count(), n - 1);
  EXPECT_EQ(out.n, n);  // state(0) .. state(n-1)
  EXPECT_EQ(allocs, 0) << "heap allocations in " << n - 1 << " realtime ticks";
}

TEST(RealtimePath, ControllerAnswerAllocatesNothing) {
  Scenario sc = short_m1();
  sc.plant.initial_state = {0.2, 0.5, 0.2, 0.5};  // on the reference: no M1 abort
  ControllerConfig cfg;
  cfg.run_id = "a-run-id-longer-than-sso";
  cfg.seed = 1;
  LastOutbox<TrialCommand> trial;
  LastOutbox<ControlCommand> cmd;
  LastOutbox<TrackingError> track;
  LastOutbox<IterationSummary> summary;
  LastOutbox<LearningChunk> chunks;
  LastOutbox<ResumeRequest> req;
  Matched state_link, committed_link, reply_link, restore_link;
  ControllerNode node(sc, cfg, {trial, cmd, track, summary, chunks, req, state_link, committed_link,
                                reply_link, restore_link});
  ManualClock clock;
  node.start(clock.now);
  ResumeReply r;
  r.run_id(cfg.run_id);
  r.request_id(node.request_id());
  r.status(RESUME_NEW_RUN);
  r.last_iteration(-1);
  r.next_iteration(0);
  r.n_ticks(sc.timing.ticks());
  node.on_reply(r, clock.now);
  node.on_timer(clock.now);
  ASSERT_EQ(trial.last.command(), TRIAL_START);
  PlantSimulator plant(sc.plant, sc.timing.dt);
  plant.reset(initial_state_for_iteration(sc.plant, 0));
  const int n = sc.timing.ticks();
  long allocs = 0;
  for (int i = 0; i < n; ++i) {  // state(n) ends the trial (the commit is then pending): not counted
    PlantState s;
    s.run_id(cfg.run_id);
    s.iteration(0);
    s.attempt(node.attempt());
    s.tick(i);
    s.t(i * sc.timing.dt);
    const auto& x = plant.state();
    s.x({x[0], x[1], x[2], x[3]});
    s.x_true(s.x());
    const long before = cmd.n;
    allocs += allocations([&] { node.on_state(s, clock.now); });
    ASSERT_EQ(cmd.n, before + 1) << "no command for tick " << i;
    plant.step(cmd.last.u());
  }
  EXPECT_GE(track.n, n / 10);  // the tracking-error samples (every 10th tick) were sent too
  EXPECT_EQ(allocs, 0) << "heap allocations in " << n << " controller answers";
}

}  // namespace
}  // namespace fjm::nodes
