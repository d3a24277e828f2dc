// PlantNode driven through the port's test double: START / ABORT / STOP, one RK4 tick per command
// of the current tick, attempt ids, the filters and counters, the command watchdog, lost
// liveliness, and the realtime zero-order hold. No DDS, no process.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "fjm/nodes/plant_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "log_capture.hpp"

namespace fjm::nodes {
namespace {

using namespace std::chrono_literals;
using testing::FakeOutbox;
using testing::ManualClock;

Scenario scenario() {
  Scenario sc = load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml");
  sc.timing.T = 0.01;  // 50 ticks
  sc.timing.Ts = 0.009;
  return sc;
}

struct Rig {
  explicit Rig(bool realtime = false, Scenario s = scenario())
      : sc(std::move(s)), n(sc.timing.ticks()), node(sc, config(realtime), out) {}
  static PlantConfig config(bool realtime) {
    PlantConfig c;
    c.run_id = "r";
    c.command_timeout = 500ms;
    c.realtime = realtime;
    return c;
  }
  TrialCommand trial(int command, int k, std::uint32_t attempt, std::string run = "r") const {
    TrialCommand c;
    c.run_id(run);
    c.iteration(k);
    c.attempt(attempt);
    c.command(command);
    c.n_ticks(n);
    c.dt(sc.timing.dt);
    return c;
  }
  ControlCommand cmd(int tick, double u, int k = 0, std::uint32_t attempt = 7) const {
    ControlCommand c;
    c.run_id("r");
    c.iteration(k);
    c.attempt(attempt);
    c.tick(tick);
    c.u(u);
    return c;
  }
  void start(int k = 0, std::uint32_t attempt = 7) {
    node.on_trial(trial(TRIAL_START, k, attempt), clock.now);
  }

  Scenario sc;
  int n;
  ManualClock clock;
  FakeOutbox<PlantState> out;
  PlantNode node;
};

void expect_state(const PlantState& s, const State& x) {
  for (int j = 0; j < 4; ++j) EXPECT_EQ(s.x()[j], x[j]) << "component " << j;
}

TEST(PlantNode, StartResetsToTheIterationsInitialStateAndPublishesStateZero) {
  Scenario sc = scenario();
  InitialDrift drift;
  drift.std = {0.01, 0.0, 0.02, 0.0};
  drift.seed = 5;
  sc.plant.initial_drift = drift;
  Rig r(false, sc);
  r.start(3, 0xabcdef01u);
  ASSERT_EQ(r.out.sent_.size(), 1u);
  const PlantState& s = r.out.sent_[0];
  EXPECT_EQ(protocol::str(s.run_id()), "r");
  EXPECT_EQ(s.iteration(), 3);
  EXPECT_EQ(s.attempt(), 0xabcdef01u);
  EXPECT_EQ(s.tick(), 0);
  EXPECT_EQ(s.t(), 0.0);
  EXPECT_EQ(s.applied_torque(), 0.0);
  const State x0 = initial_state_for_iteration(sc.plant, 3);
  expect_state(s, x0);
  EXPECT_NE(x0[0], sc.plant.initial_state[0]);  // the drift is applied
  EXPECT_TRUE(r.node.active());
}

TEST(PlantNode, StartWithAnotherTickCountOrStepIsIgnored) {
  Rig r;
  TrialCommand c = r.trial(TRIAL_START, 0, 7);
  c.n_ticks(r.n + 1);
  r.node.on_trial(c, r.clock.now);
  c = r.trial(TRIAL_START, 0, 7);
  c.dt(r.sc.timing.dt * 2);
  r.node.on_trial(c, r.clock.now);
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_FALSE(r.node.active());
}

TEST(PlantNode, OneRk4TickPerCommandOfTheCurrentTick) {
  Rig r;
  r.start();
  PlantSimulator ref(r.sc.plant, r.sc.timing.dt);
  ref.reset(initial_state_for_iteration(r.sc.plant, 0));
  r.out.take();
  for (int i = 0; i < r.n; ++i) {
    const double u = 30.0 * std::sin(0.3 * i);  // saturates now and then (u_max 20, u_min -8)
    r.node.on_command(r.cmd(i, u), r.clock.now);
    const double applied = ref.step(u);
    auto s = r.out.take();
    ASSERT_EQ(s.size(), 1u) << "tick " << i;
    EXPECT_EQ(s[0].tick(), i + 1);
    EXPECT_EQ(s[0].t(), (i + 1) * r.sc.timing.dt);
    EXPECT_EQ(s[0].applied_torque(), applied);
    EXPECT_EQ(s[0].attempt(), 7u);
    expect_state(s[0], ref.state());
  }
  EXPECT_FALSE(r.node.active());  // state(n) published: the trial is over
  EXPECT_EQ(r.node.trials_done(), 1);
  r.node.on_command(r.cmd(r.n, 1.0), r.clock.now);
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 1);
}

TEST(PlantNode, FiltersAndCountsEveryIgnoredSample) {
  Rig r;
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);  // no trial: stale
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 1);
  r.node.on_trial(r.trial(TRIAL_START, 0, 7, "other"), r.clock.now);  // another run's start
  EXPECT_FALSE(r.node.active());
  r.start();
  r.out.take();
  ControlCommand c = r.cmd(0, 1.0);
  c.run_id("other");
  r.node.on_command(c, r.clock.now);
  EXPECT_EQ(r.node.filter().count(Reject::ForeignRun), 2);
  r.node.on_command(r.cmd(0, std::numeric_limits<double>::quiet_NaN()), r.clock.now);
  r.node.on_command(r.cmd(0, -std::numeric_limits<double>::infinity()), r.clock.now);
  EXPECT_EQ(r.node.filter().count(Reject::NonFinite), 2);
  r.node.on_command(r.cmd(0, 1.0, 0, 8), r.clock.now);  // another attempt
  r.node.on_command(r.cmd(0, 1.0, 1, 7), r.clock.now);  // another iteration
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 3);
  r.node.on_command(r.cmd(1, 1.0), r.clock.now);  // ahead
  EXPECT_EQ(r.node.filter().count(Reject::OutOfOrder), 1);
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_EQ(r.node.tick(), 0);
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  EXPECT_EQ(r.out.take().size(), 1u);
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);  // repeat of tick 0
  EXPECT_EQ(r.node.filter().count(Reject::OutOfOrder), 2);
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_EQ(r.node.filter().summary(), "2 of other runs, 3 stale, 2 out of order, 2 non-finite");
  EXPECT_EQ(r.node.counters(),
            "ignored samples: 2 of other runs, 3 stale, 2 out of order, 2 non-finite; 0 trials "
            "aborted by timeout, 0 by lost liveliness");
}

using PlantLog = fjm::testing::LogCapture;

// A plant of another run id says at once which start it ignores.
TEST(PlantNode, StartOfAnotherRunIsLoggedAtOnceOncePerRun) {
  PlantLog log;
  Rig r;
  r.node.on_trial(r.trial(TRIAL_START, 0, 7, "mine"), r.clock.now);
  EXPECT_EQ(log.count("start of iteration 0 of run 'mine' ignored: this plant serves run 'r' (a "
                      "controller of run 'mine' needs a plant started with --run-id mine)"),
            1)
      << log.text();
  for (int k = 0; k < 5; ++k) r.node.on_trial(r.trial(TRIAL_START, 0, 8 + k, "mine"), r.clock.now);
  r.node.on_trial(r.trial(TRIAL_ABORT, 0, 8, "mine"), r.clock.now);
  EXPECT_EQ(log.count("of run 'mine' ignored"), 1) << log.text();
  r.node.on_trial(r.trial(TRIAL_ABORT, 3, 1, "abort-only"), r.clock.now);  // no start: not named
  EXPECT_EQ(log.count("abort-only"), 0) << log.text();
  r.node.on_trial(r.trial(TRIAL_START, 2, 9, "yours"), r.clock.now);
  EXPECT_EQ(log.count("start of iteration 2 of run 'yours' ignored: this plant serves run 'r'"), 1)
      << log.text();
  EXPECT_EQ(r.node.foreign_starts(), (std::set<std::string>{"mine", "yours"}));
  EXPECT_FALSE(r.node.active());
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_EQ(r.node.filter().count(Reject::ForeignRun), 9);
  // Its own run still starts.
  r.start();
  EXPECT_TRUE(r.node.active());
  EXPECT_EQ(r.out.take().size(), 1u);
}

TEST(PlantNode, ForeignRunIdsNamedAreBounded) {
  PlantLog log;
  Rig r;
  for (int i = 0; i < 1000; ++i)
    r.node.on_trial(r.trial(TRIAL_START, 0, 7, "x" + std::to_string(i)), r.clock.now);
  EXPECT_EQ(r.node.foreign_starts().size(), PlantNode::kMaxForeignRuns);
  EXPECT_EQ(log.count("ignored: this plant serves run 'r'"), int(PlantNode::kMaxForeignRuns));
  EXPECT_EQ(log.count("starts of more than 16 other runs ignored"), 1) << log.text();
  EXPECT_EQ(r.node.filter().count(Reject::ForeignRun), 1000);
}

TEST(PlantNode, NewStartDropsTheTrialAndOldAttemptIsStale) {
  Rig r;
  r.start(0, 7);
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  r.start(0, 9);  // the controller restarted the iteration
  auto s = r.out.take();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[2].tick(), 0);
  EXPECT_EQ(s[2].attempt(), 9u);
  expect_state(s[2], initial_state_for_iteration(r.sc.plant, 0));
  r.node.on_command(r.cmd(1, 1.0, 0, 7), r.clock.now);  // the old attempt's next command
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 1);
  r.node.on_command(r.cmd(0, 1.0, 0, 9), r.clock.now);
  EXPECT_EQ(r.out.take().size(), 1u);
}

TEST(PlantNode, AbortAndStopEndTheTrial) {
  Rig r;
  r.start();
  r.node.on_trial(r.trial(TRIAL_ABORT, 0, 7, "other"), r.clock.now);  // not ours
  EXPECT_TRUE(r.node.active());
  r.node.on_trial(r.trial(TRIAL_ABORT, 0, 7), r.clock.now);
  EXPECT_FALSE(r.node.active());
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 1);
  r.start(1, 8);
  r.node.on_trial(r.trial(TRIAL_STOP, 3, 0), r.clock.now);
  EXPECT_FALSE(r.node.active());
}

TEST(PlantNode, CommandTimeoutAbortsTheTrial) {
  Rig r;
  r.start();
  r.node.on_command(r.cmd(0, 1.0), r.clock.advance(300ms));
  r.node.on_timer(r.clock.advance(500ms));  // 500 ms after the last state: not yet
  EXPECT_TRUE(r.node.active());
  r.node.on_timer(r.clock.advance(1ms));
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.timeouts(), 1);
  r.node.on_timer(r.clock.advance(1000ms));  // counted once
  EXPECT_EQ(r.node.timeouts(), 1);
  r.node.on_command(r.cmd(1, 1.0), r.clock.now);
  EXPECT_EQ(r.node.filter().count(Reject::Stale), 1);
  r.start(0, 9);  // waits for a new start
  EXPECT_TRUE(r.node.active());
  EXPECT_NE(r.node.counters().find("1 trials aborted by timeout"), std::string::npos);
}

// A restarted controller's command of tick 0 can come by the reliable repair, later
// than command_timeout (its writer not yet matched by this plant's reader): the plant waits for
// it up to first_command_timeout (2 s) and the trial goes on; before, it aborted at 500 ms and
// the controller waited its plant timeout (2 s) to start the iteration again.
TEST(PlantNode, TheFirstCommandOfATrialMayComeUpToTheFirstCommandTimeout) {
  Rig r;
  r.start();
  ASSERT_EQ(r.out.take().size(), 1u);  // state(0)
  r.node.on_timer(r.clock.advance(1200ms));
  EXPECT_TRUE(r.node.active());
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  auto s = r.out.take();
  ASSERT_EQ(s.size(), 1u);  // state(1): the trial goes on
  EXPECT_EQ(s[0].tick(), 1);
  EXPECT_EQ(r.node.timeouts(), 0);
  // A trial whose first command never comes is aborted at first_command_timeout.
  r.start(0, 8);
  r.node.on_timer(r.clock.advance(2000ms));
  EXPECT_TRUE(r.node.active());
  r.node.on_timer(r.clock.advance(1ms));
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.timeouts(), 1);
}

TEST(PlantNode, ControllerLostAbortsAnActiveTrialOnly) {
  Rig r;
  r.node.on_controller_lost(r.clock.now);
  EXPECT_EQ(r.node.liveliness_aborts(), 0);
  r.start();
  r.node.on_command(r.cmd(0, 1.0), r.clock.advance(10ms));
  r.node.on_controller_lost(r.clock.advance(1001ms));  // silent for more than the lease
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.liveliness_aborts(), 1);
  EXPECT_NE(r.node.counters().find("1 by lost liveliness"), std::string::npos);
}

// The dead controller's command writer loses liveliness about 1 s after a SIGKILL,
// while the restarted controller's trial runs (or waits for its first command, not yet matched
// by this plant's reader: no live writer seen). That trial heard from its controller within the
// lease: it goes on (before, it was aborted, and the controller waited its plant timeout).
TEST(PlantNode, ControllerLostDoesNotAbortATrialWhoseControllerWasHeardWithinTheLease) {
  Rig r;
  r.start();
  r.node.on_controller_lost(r.clock.advance(1500ms));  // tick 0: within first_command_timeout
  EXPECT_TRUE(r.node.active());
  r.node.on_command(r.cmd(0, 1.0), r.clock.advance(100ms));
  r.node.on_controller_lost(r.clock.advance(999ms));  // the last command 999 ms ago
  EXPECT_TRUE(r.node.active());
  EXPECT_EQ(r.node.liveliness_aborts(), 0);
  r.node.on_command(r.cmd(1, 1.0), r.clock.now);
  EXPECT_EQ(r.out.take().back().tick(), 2);
  r.node.on_controller_lost(r.clock.advance(1000ms));  // silent for the whole lease
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.liveliness_aborts(), 1);
}

TEST(PlantNode, RealtimeHoldsTheLatestCommandAndCountsLateOnes) {
  Rig r(true);
  r.start();
  PlantSimulator ref(r.sc.plant, r.sc.timing.dt);
  ref.reset(initial_state_for_iteration(r.sc.plant, 0));
  r.out.take();
  // Commands do not step the plant in realtime mode.
  r.node.on_command(r.cmd(0, 2.0), r.clock.now);
  EXPECT_TRUE(r.out.sent_.empty());
  r.node.on_timer(r.clock.advance(2000ms));  // the lockstep watchdog is off in realtime mode
  EXPECT_TRUE(r.node.active());
  r.clock.advance(-2000ms);
  EXPECT_TRUE(r.node.on_period(r.clock.advance(1ms)));  // tick 0 with u(0) = 2
  ref.step(2.0);
  EXPECT_TRUE(r.node.on_period(r.clock.advance(1ms)));  // no command of tick 1: late, held 2
  ref.step(2.0);
  r.node.on_command(r.cmd(2, -1.0), r.clock.now);
  r.node.on_command(r.cmd(1, 5.0), r.clock.now);  // older than the held one: out of order
  EXPECT_EQ(r.node.filter().count(Reject::OutOfOrder), 1);
  EXPECT_TRUE(r.node.on_period(r.clock.advance(1ms)));
  ref.step(-1.0);
  auto s = r.out.take();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[2].tick(), 3);
  expect_state(s[2], ref.state());
  EXPECT_EQ(r.node.late(), 1);
  ASSERT_EQ(r.node.late_bursts().bursts(), 1);  // the command of tick 1
  EXPECT_EQ(r.node.late_bursts().burst(0).first, 1);
  EXPECT_EQ(r.node.late_bursts().burst(0).periods, 1);
  // No command within the timeout: the trial is aborted.
  EXPECT_TRUE(r.node.on_period(r.clock.advance(501ms)));
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.timeouts(), 1);
  EXPECT_TRUE(r.out.sent_.empty());
  EXPECT_FALSE(r.node.on_period(r.clock.advance(1ms)));  // inactive: the owner resynchronises
}

TEST(PlantNode, RealtimeTrialEndsAtTickN) {
  Rig r(true);
  r.start();
  for (int i = 0; i < r.n; ++i) {
    r.node.on_command(r.cmd(i, 0.5), r.clock.now);
    ASSERT_TRUE(r.node.on_period(r.clock.advance(1ms)));
  }
  EXPECT_FALSE(r.node.active());
  EXPECT_EQ(r.node.late(), 0);
  EXPECT_EQ(r.node.trials_done(), 1);
  EXPECT_EQ(r.out.sent_.back().tick(), r.n);
}

// One controller per trial: the participant whose START began the trial owns it; commands and
// ABORTs of another participant (a second controller with a valid identity) are refused,
// counted and named once; a START of another participant (a restarted controller) takes over.
TEST(PlantNode, CommandsAndAbortsOfAnotherParticipantThanTheStartersAreRefused) {
  PlantLog log;
  Rig r;
  Source a, b;
  a.known = b.known = true;
  a.prefix[0] = 1;
  b.prefix[0] = 2;
  {
    SampleSourceScope s(a);
    r.start();
  }
  ASSERT_EQ(r.out.take().size(), 1u);  // state(0)
  {
    SampleSourceScope s(b);
    r.node.on_command(r.cmd(0, 20.0), r.clock.now);
    r.node.on_trial(r.trial(TRIAL_ABORT, 0, 7), r.clock.now);
  }
  EXPECT_TRUE(r.out.take().empty());
  EXPECT_TRUE(r.node.active());
  EXPECT_EQ(r.node.tick(), 0);
  {
    SampleSourceScope s(a);
    r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  }
  EXPECT_EQ(r.out.take().size(), 1u);
  EXPECT_EQ(r.node.tick(), 1);
  EXPECT_EQ(r.node.controller_writers().refused(), 2);
  EXPECT_EQ(log.count("command of tick 0 of run 'r' from participant "
                      "02.00.00.00.00.00.00.00.00.00.00.00 ignored: this trial's controller is "
                      "participant 01.00.00.00.00.00.00.00.00.00.00.00 (a second controller on the "
                      "run?)"),
            1)
      << log.text();
  EXPECT_NE(r.node.counters().find("; 2 samples of another participant than the trial's controller (1 participant(s))"),
            std::string::npos)
      << r.node.counters();
  {
    SampleSourceScope s(b);  // a restarted controller: its START begins a trial of its own
    r.start(1, 8);
    r.node.on_command(r.cmd(0, 1.0, 1, 8), r.clock.now);
  }
  EXPECT_EQ(r.node.iteration(), 1);
  EXPECT_EQ(r.node.tick(), 1);
  {
    SampleSourceScope s(a);  // now the other one
    r.node.on_trial(r.trial(TRIAL_STOP, 1, 8), r.clock.now);
  }
  EXPECT_TRUE(r.node.active());
  EXPECT_EQ(r.node.controller_writers().refused(), 3);
}

// Samples of no known participant (test ports, Cyclone DDS services) are never refused.
TEST(PlantNode, SamplesOfNoKnownParticipantAreNotRefused) {
  Rig r;
  Source a;
  a.known = true;
  {
    SampleSourceScope s(a);
    r.start();
  }
  r.node.on_command(r.cmd(0, 1.0), r.clock.now);
  EXPECT_EQ(r.node.tick(), 1);
  EXPECT_EQ(r.node.controller_writers().refused(), 0);
}

}  // namespace
}  // namespace fjm::nodes
