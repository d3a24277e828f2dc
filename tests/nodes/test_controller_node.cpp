// ControllerNode driven through the port's test double (FakeOutbox / FakeLink / ManualClock): the
// resume handshake, the lockstep trial, attempt ids, the plant timeout, the commit gate, the
// filters and counters, STOP and interrupt. No DDS, no process.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "fjm/nodes/controller_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/core/plant.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "log_capture.hpp"

namespace fjm::nodes {
namespace {

using namespace std::chrono_literals;
using fjm::testing::LogCapture;
using testing::FakeLink;
using testing::FakeOutbox;
using testing::ManualClock;
using Phase = ControllerNode::Phase;


// The short M1 scenario cut to 50 ticks per trial (fast), started on the reference (no initial
// error: the constraint band is not left in so short a Ts).
Scenario small_scenario(int iterations = 3) {
  Scenario sc = load_scenario_file(std::string(FJM_SCENARIO_DIR) + "/short_m1_T1.yaml");
  sc.timing.T = 0.01;
  sc.timing.Ts = 0.009;
  sc.plant.initial_state = {0.2, 0.5, 0.2, 0.5};
  sc.timing.iterations = iterations;
  return sc;
}

struct Rig {
  explicit Rig(Scenario s = small_scenario(), ControllerConfig c = config())
      : sc(std::move(s)),
        n(sc.timing.ticks()),
        plant(sc.plant, sc.timing.dt),
        node(sc, c, {trial, cmd, track, summary, chunks, req, state_link, committed_link, reply_link,
                     restore_link}) {}

  static ControllerConfig config() {
    ControllerConfig c;
    c.run_id = "r";
    c.seed = 42;
    c.trace_every = 10;
    return c;
  }

  // start() and a NEW_RUN reply: the node is then waiting for the plant at iteration 0.
  void start_new_run() {
    node.start(clock.now);
    ASSERT_EQ(req.sent_.size(), 1u);
    node.on_reply(reply(RESUME_NEW_RUN, -1, 0), clock.now);
    ASSERT_TRUE(node.resumed());
  }
  ResumeReply reply(int status, int last, int next, std::uint64_t id = 0) {
    ResumeReply r;
    r.run_id("r");
    r.request_id(id ? id : node.request_id());
    r.status(status);
    r.last_iteration(last);
    r.next_iteration(next);
    r.n_ticks(n);
    return r;
  }
  // on_timer until the START of the next trial; returns it (the plant is reset to its state).
  TrialCommand begin() {
    node.on_timer(clock.now);
    auto t = trial.take();
    EXPECT_EQ(t.size(), 1u);
    EXPECT_EQ(t.back().command(), TRIAL_START);
    plant.reset(initial_state_for_iteration(sc.plant, t.back().iteration()));
    return t.back();
  }
  PlantState state(int tick, std::string run = "r") const {
    PlantState s;
    s.run_id(run);
    s.iteration(node.iteration());
    s.attempt(node.attempt());
    s.tick(tick);
    s.t(tick * sc.timing.dt);
    const auto& x = plant.state();
    s.x({x[0], x[1], x[2], x[3]});
    return s;
  }
  // Feeds state(tick) and steps the plant with the answer; false if no command came back.
  bool tick(int i) {
    node.on_state(state(i), clock.now);
    auto c = cmd.take();
    if (c.empty()) return false;
    EXPECT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0].tick(), i);
    EXPECT_EQ(c[0].attempt(), node.attempt());
    plant.step(c[0].u());
    return true;
  }
  // A whole lockstep trial: ticks 0..n.
  void run_trial() {
    for (int i = 0; i < n; ++i) ASSERT_TRUE(tick(i)) << "tick " << i;
    node.on_state(state(n), clock.now);
    EXPECT_TRUE(cmd.take().empty());  // no command after the last state
  }
  // The learning samples the node sent, reassembled; the commit a memory would answer.
  LearningCommitted commit_of_sent(int k) {
    protocol::ChunkAssembler as("r", k, n);
    for (const auto& c : chunks.sent_) as.add(c);
    EXPECT_TRUE(as.complete());
    LearningCommitted c;
    c.run_id("r");
    c.iteration(k);
    c.samples(int(as.trajectory().samples()));
    c.checksum(fjm::checksum(as.trajectory()));
    c.ok(true);
    return c;
  }

  Scenario sc;
  int n;
  PlantSimulator plant;
  ManualClock clock;
  FakeOutbox<TrialCommand> trial;
  FakeOutbox<ControlCommand> cmd;
  FakeOutbox<TrackingError> track;
  FakeOutbox<IterationSummary> summary;
  FakeOutbox<LearningChunk> chunks;
  FakeOutbox<ResumeRequest> req;
  FakeLink state_link, committed_link, reply_link, restore_link;
  ControllerNode node;
};

// --- resume handshake -------------------------------------------------------------------------

TEST(ControllerNode, NewRunStartsAtIterationZero) {
  Rig r;
  r.node.start(r.clock.now);
  ASSERT_EQ(r.req.sent_.size(), 1u);
  const ResumeRequest& q = r.req.sent_[0];
  EXPECT_EQ(protocol::str(q.run_id()), "r");
  EXPECT_NE(q.request_id(), 0u);
  EXPECT_EQ(q.request_id(), r.node.request_id());
  EXPECT_EQ(protocol::str(q.scenario_hash()), scenario_hash_hex(r.sc));
  EXPECT_FALSE(q.new_run());
  EXPECT_EQ(r.node.phase(), Phase::Requesting);
  EXPECT_FALSE(r.node.resumed());
  r.node.on_reply(r.reply(RESUME_NEW_RUN, -1, 0), r.clock.now);
  EXPECT_TRUE(r.node.resumed());
  EXPECT_EQ(r.node.first(), 0);
  EXPECT_EQ(r.node.last(), 3);
  EXPECT_FALSE(r.node.has_previous());
  EXPECT_TRUE(r.node.has_pending_work());  // start the trial at once
  const TrialCommand t = r.begin();
  EXPECT_EQ(t.iteration(), 0);
  EXPECT_EQ(t.attempt(), r.node.attempt());
  EXPECT_EQ(t.n_ticks(), r.n);
  EXPECT_EQ(t.dt(), r.sc.timing.dt);
  const State x0 = initial_state_for_iteration(r.sc.plant, 0);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(t.initial_state()[j], x0[j]);
  EXPECT_EQ(r.node.phase(), Phase::Trial);
}

TEST(ControllerNode, NewRunFlagIsSent) {
  ControllerConfig c = Rig::config();
  c.new_run = true;
  Rig r(small_scenario(), c);
  r.node.start(r.clock.now);
  ASSERT_EQ(r.req.sent_.size(), 1u);
  EXPECT_TRUE(r.req.sent_[0].new_run());
}

TEST(ControllerNode, WaitsForEveryMemoryEndpointThenRequests) {
  Rig r;
  r.restore_link.matched_ = 0;
  r.node.start(r.clock.now);
  EXPECT_TRUE(r.req.sent_.empty());
  EXPECT_EQ(r.node.phase(), Phase::Discovering);
  r.node.on_timer(r.clock.advance(500ms));
  EXPECT_TRUE(r.req.sent_.empty());
  r.restore_link.matched_ = 1;
  r.node.on_timer(r.clock.advance(20ms));
  EXPECT_EQ(r.req.sent_.size(), 1u);
  EXPECT_EQ(r.node.phase(), Phase::Requesting);
}

// A plant half seen (its state writer matched, its trial and command readers not: a discovery or
// a secured key exchange not finished) is named topic by topic in the waiting line.
TEST(ControllerNode, WaitingForAPlantHalfSeenSaysWhichTopicsMatched) {
  LogCapture log;
  Rig r;
  r.trial.matched_ = 0;
  r.cmd.matched_ = 0;
  r.start_new_run();
  r.node.on_timer(r.clock.now);
  EXPECT_EQ(log.count("waiting for the plant (fjm-plant --run-id r) on domain 0; peers matched per "
                      "topic: fjm/trial_command 0, fjm/control_command 0, fjm/plant_state 1\n"),
            1)
      << log.text();
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
}

TEST(ControllerNode, NoMemoryExitsWith4AfterTheTimeout) {
  Rig r;
  r.chunks.matched_ = 0;
  r.node.start(r.clock.now);
  r.node.on_timer(r.clock.advance(10000ms));
  EXPECT_FALSE(r.node.finished());  // at the deadline, not yet
  r.node.on_timer(r.clock.advance(1ms));
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitNoMemory);
  EXPECT_NE(r.node.message().find("no learning memory"), std::string::npos) << r.node.message();
  // which of the memory's topics matched (here all but the chunk reader)
  EXPECT_NE(r.node.message().find("(peers matched per topic: fjm/resume_request 1, fjm/resume_reply "
                                  "1, fjm/learning_restore 1, fjm/learning_chunk 0, "
                                  "fjm/learning_committed 1)"),
            std::string::npos)
      << r.node.message();
  EXPECT_TRUE(r.req.sent_.empty());
  EXPECT_TRUE(r.trial.sent_.empty());
}

// The first repeats come soon (a restarted controller's first request is often
// answered to the dead controller's reader only; with a repeat every second, that second was in
// every such recovery): after 250 ms, then 500 ms, then every second, always the same id.
TEST(ControllerNode, RequestRepeatedSoonThenEverySecondWithTheSameIdUntilTheTimeout) {
  Rig r;
  r.node.start(r.clock.now);
  const auto id = r.node.request_id();
  r.node.on_timer(r.clock.advance(249ms));
  EXPECT_EQ(r.req.sent_.size(), 1u);
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_EQ(r.req.sent_.size(), 2u);  // 250 ms
  r.node.on_timer(r.clock.advance(499ms));
  EXPECT_EQ(r.req.sent_.size(), 2u);
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_EQ(r.req.sent_.size(), 3u);  // 750 ms
  r.node.on_timer(r.clock.advance(999ms));
  EXPECT_EQ(r.req.sent_.size(), 3u);
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_EQ(r.req.sent_.size(), 4u);  // 1.75 s: the wait is now request_repeat (1 s)
  for (int s = 0; s < 8; ++s) r.node.on_timer(r.clock.advance(1000ms));
  ASSERT_EQ(r.req.sent_.size(), 12u);  // and 2.75, ..., 9.75 s
  for (const auto& q : r.req.sent_) EXPECT_EQ(q.request_id(), id);
  EXPECT_FALSE(r.node.finished());
  r.node.on_timer(r.clock.advance(250ms));  // 10 s: the deadline itself
  EXPECT_FALSE(r.node.finished());
  r.node.on_timer(r.clock.advance(1ms));
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitNoMemory);
  EXPECT_NE(r.node.message().find("did not answer the resume request"), std::string::npos);
}

TEST(ControllerNode, ReplyToAnotherRequestOrRunIsIgnoredAndCounted) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_REFUSED, -1, 0, r.node.request_id() + 2), r.clock.now);
  ResumeReply foreign = r.reply(RESUME_REFUSED, -1, 0);
  foreign.run_id("other");
  r.node.on_reply(foreign, r.clock.now);
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.phase(), Phase::Requesting);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 1);
  EXPECT_EQ(r.node.memory_filter().count(Reject::ForeignRun), 1);
  EXPECT_EQ(r.node.state_filter().total(), 0);
  r.node.on_reply(r.reply(RESUME_NEW_RUN, -1, 0), r.clock.now);
  EXPECT_TRUE(r.node.resumed());
  // A repeat of the same reply (the memory answers a repeated request again): counted, no effect.
  r.node.on_reply(r.reply(RESUME_NEW_RUN, -1, 0), r.clock.now);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 2);
}

TEST(ControllerNode, RefusedExitsWith3) {
  Rig r;
  r.node.start(r.clock.now);
  ResumeReply rep = r.reply(RESUME_REFUSED, -1, 0);
  rep.message("scenario hash differs; use --new-run");
  r.node.on_reply(rep, r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitRefused);
  EXPECT_NE(r.node.message().find("refused run 'r'"), std::string::npos);
  EXPECT_NE(r.node.message().find("--new-run"), std::string::npos);
  EXPECT_TRUE(r.node.has_pending_work());  // the owner's loop ends at once
  EXPECT_TRUE(r.trial.sent_.empty());
}

LearningTrajectory stored(int k, int n) {
  LearningTrajectory lt;
  lt.iteration = k;
  lt.resize(n);
  for (std::size_t i = 0; i < lt.theta.size(); ++i) lt.theta[i] = 0.001 * double(i) - 0.3;
  for (std::size_t i = 0; i < lt.delta.size(); ++i) lt.delta[i] = 1.0 / (1.0 + double(i));
  return lt;
}

TEST(ControllerNode, ResumeRestoresTheLastIterationAndStartsTheNext) {
  Rig r;
  r.node.start(r.clock.now);
  const LearningTrajectory lt = stored(1, r.n);
  auto cs = protocol::to_chunks("r", lt, 20);  // 51 samples: 3 chunks
  ASSERT_EQ(cs.size(), 3u);
  r.node.on_restore(cs[2], r.clock.now);  // before the reply: kept
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  EXPECT_EQ(r.node.phase(), Phase::Restoring);
  EXPECT_FALSE(r.node.resumed());
  r.node.on_restore(cs[0], r.clock.now);
  r.node.on_restore(cs[0], r.clock.now);  // duplicate: ignored, counted
  EXPECT_EQ(r.node.memory_filter().count(Reject::Duplicate), 1);
  LearningChunk other = cs[1];
  other.iteration(0);  // another iteration's chunk: ignored, counted
  r.node.on_restore(other, r.clock.now);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 1);
  EXPECT_FALSE(r.node.resumed());
  r.node.on_restore(cs[1], r.clock.now);
  ASSERT_TRUE(r.node.resumed());
  EXPECT_EQ(r.node.first(), 2);
  ASSERT_TRUE(r.node.has_previous());
  EXPECT_EQ(fjm::checksum(r.node.previous()), fjm::checksum(lt));
  EXPECT_EQ(r.node.previous().theta, lt.theta);
  EXPECT_EQ(r.begin().iteration(), 2);
}

TEST(ControllerNode, ResumeUsesTheRestoredLearningAsPrevious) {
  // Same figures as an in-process controller started from the same stored iteration.
  Rig r;
  r.node.start(r.clock.now);
  const LearningTrajectory lt = stored(0, r.n);
  r.node.on_reply(r.reply(RESUME_RESUME, 0, 1), r.clock.now);
  for (const auto& c : protocol::to_chunks("r", lt)) r.node.on_restore(c, r.clock.now);
  ASSERT_EQ(r.node.first(), 1);
  r.begin();
  r.run_trial();
  r.node.on_timer(r.clock.now);
  r.node.on_committed(r.commit_of_sent(1), r.clock.now);
  const auto res = r.node.take_results();
  ASSERT_EQ(res.size(), 1u);

  Controller ctrl(r.sc);
  PlantSimulator p(r.sc.plant, r.sc.timing.dt);
  p.reset(initial_state_for_iteration(r.sc.plant, 1));
  ctrl.begin_iteration(1, &lt);
  for (int i = 0; i <= r.n; ++i) {
    const TickOutput o = ctrl.step(i, p.state());
    if (i < r.n) p.step(o.u);
  }
  EXPECT_EQ(res[0].J, ctrl.figures().J);
  EXPECT_EQ(res[0].delta_T, ctrl.figures().delta_T);
  EXPECT_EQ(res[0].theta_T, ctrl.figures().theta_T);
}

TEST(ControllerNode, ResumePastTheLastIterationStopsAtOnce) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 2, 3), r.clock.now);
  for (const auto& c : protocol::to_chunks("r", stored(2, r.n))) r.node.on_restore(c, r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitOk);
  ASSERT_EQ(r.trial.sent_.size(), 1u);
  EXPECT_EQ(r.trial.sent_[0].command(), TRIAL_STOP);
  EXPECT_EQ(r.trial.sent_[0].iteration(), 3);
}

TEST(ControllerNode, BadRestoreChunkExitsWith5) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  auto cs = protocol::to_chunks("r", stored(1, r.n));
  cs[0].total_ticks(r.n + 7);  // another iteration length
  r.node.on_restore(cs[0], r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("bad restore chunk"), std::string::npos) << r.node.message();
}

TEST(ControllerNode, NonFiniteRestoreChunkExitsWith5) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  auto cs = protocol::to_chunks("r", stored(1, r.n));
  cs[0].delta()[3] = std::numeric_limits<double>::quiet_NaN();
  r.node.on_restore(cs[0], r.clock.now);
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
}

// Through fjm/learning_restore: first_tick 2147483647 + count 1 overflowed
// the assembler's range check and crashed the controller.
TEST(ControllerNode, RestoreChunkAtIntMaxIsRejectedNotACrash) {
  Rig r;
  r.node.start(r.clock.now);
  auto c = protocol::to_chunks("r", stored(1, r.n))[0];
  c.first_tick(2147483647);
  c.count(1);
  c.theta().resize(kRules);
  c.delta().resize(1);
  r.node.on_restore(c, r.clock.now);  // before the reply: rejected, counted
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.memory_filter().count(Reject::Malformed), 1);
  auto other = c;
  other.iteration(7);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  r.node.on_restore(other, r.clock.now);  // another iteration: rejected, counted
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.memory_filter().count(Reject::Malformed), 2);
  r.node.on_restore(c, r.clock.now);  // the restore it waits for: the resume fails, says why
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("bad restore chunk from the memory (restore chunk of iteration "
                                  "1 at tick 2147483647: chunk [2147483647, +1) outside 0..50)"),
            std::string::npos)
      << r.node.message();
}

// A chunk whose count does not match its sequences, for another (future)
// iteration, is rejected and counted; the run goes on.
TEST(ControllerNode, MalformedRestoreChunkOfAnotherIterationIsCountedNotFatal) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  const LearningTrajectory lt = stored(1, r.n);
  auto cs = protocol::to_chunks("r", lt, 20);
  auto future = cs[0];
  future.iteration(5);
  future.count(19);  // 20 rows of theta and delta
  r.node.on_restore(future, r.clock.now);
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.memory_filter().count(Reject::Malformed), 1);
  for (const auto& c : cs) r.node.on_restore(c, r.clock.now);
  ASSERT_TRUE(r.node.resumed());
  EXPECT_EQ(r.node.first(), 2);
  EXPECT_EQ(fjm::checksum(r.node.previous()), fjm::checksum(lt));
  // After the resume, too: rejected, counted.
  r.node.on_restore(future, r.clock.now);
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.memory_filter().count(Reject::Malformed), 2);
}

TEST(ControllerNode, MalformedRestoreChunkBeforeTheReplyIsNamedAtTheTimeout) {
  Rig r;
  r.node.start(r.clock.now);
  auto c = protocol::to_chunks("r", stored(1, r.n), 20)[1];
  c.delta().pop_back();
  r.node.on_restore(c, r.clock.now);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Malformed), 1);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  r.node.on_timer(r.clock.advance(20001ms));
  ASSERT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("a malformed one came before the reply: restore chunk of "
                                  "iteration 1 at tick 20: chunk sizes do not match its count"),
            std::string::npos)
      << r.node.message();
}

TEST(ControllerNode, RestoreChunksBeforeTheReplyAreBounded) {
  Rig r;
  r.node.start(r.clock.now);
  const auto c = protocol::to_chunks("r", stored(1, r.n))[0];
  for (int i = 0; i < 1000; ++i) r.node.on_restore(c, r.clock.now);
  // n = 50: one chunk per restore; 2 + 8 kept, the others rejected.
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 1000 - 10);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  ASSERT_TRUE(r.node.resumed());  // the first kept one completes it
  EXPECT_EQ(r.node.first(), 2);
}

TEST(ControllerNode, IncompleteRestoreExitsWith5AfterTheTimeout) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 1, 2), r.clock.now);
  auto cs = protocol::to_chunks("r", stored(1, r.n), 20);
  r.node.on_restore(cs[0], r.clock.now);
  r.node.on_timer(r.clock.advance(19000ms));
  EXPECT_FALSE(r.node.finished());
  r.node.on_timer(r.clock.advance(1001ms));  // memory_timeout after the discovery deadline
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("sent 20 of 51 stored samples of iteration 1"), std::string::npos)
      << r.node.message();
}

// --- lockstep trial ---------------------------------------------------------------------------

TEST(ControllerNode, WaitsForThePlantThenStarts) {
  Rig r;
  r.state_link.matched_ = 0;
  r.start_new_run();
  r.node.on_timer(r.clock.now);
  r.node.on_timer(r.clock.advance(15000ms));
  EXPECT_TRUE(r.trial.sent_.empty());
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
  r.state_link.matched_ = 1;
  EXPECT_EQ(r.begin().iteration(), 0);
}

TEST(ControllerNode, WaitingForThePlantIsLoggedEveryTenSeconds) {
  LogCapture log;
  Rig r;
  r.state_link.matched_ = 0;
  r.trial.matched_ = 0;
  r.cmd.matched_ = 0;
  r.start_new_run();
  r.node.on_timer(r.clock.now);
  EXPECT_EQ(log.count("waiting for the plant (fjm-plant --run-id r) on domain 0\n"), 1) << log.text();
  for (int i = 0; i < 49; ++i) r.node.on_timer(r.clock.advance(200ms));  // 9.8 s
  EXPECT_EQ(log.count("waiting for the plant"), 1);
  r.node.on_timer(r.clock.advance(200ms));
  EXPECT_EQ(log.count("waiting for the plant (fjm-plant --run-id r) on domain 0 (10 s so far)"), 1)
      << log.text();
  r.node.on_timer(r.clock.advance(10000ms));
  EXPECT_EQ(log.count("(20 s so far)"), 1);
  EXPECT_EQ(log.count("plant found"), 0);
  r.state_link.matched_ = 1;
  r.trial.matched_ = 1;
  r.cmd.matched_ = 1;
  r.begin();
  EXPECT_EQ(log.count("plant found"), 1);
}

TEST(ControllerNode, TheFinalLineCountsTheIgnoredStatesAndRestarts) {
  LogCapture log;
  ControllerConfig c = Rig::config();
  c.iterations = 1;
  Rig r(small_scenario(), c);
  r.start_new_run();
  r.begin();
  r.node.on_state(r.state(0, "other"), r.clock.now);
  r.node.on_timer(r.clock.advance(2001ms));  // plant timeout: one restart
  ASSERT_EQ(r.trial.take().size(), 1u);        // the ABORT
  r.begin();
  r.node.on_state(r.state(3), r.clock.now);  // out of order
  r.run_trial();
  r.node.on_timer(r.clock.now);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  ASSERT_TRUE(r.node.finished());
  EXPECT_EQ(log.count("run 'r' complete: iterations 0..0 (1 in this process); ignored plant states: "
                      "1 of other runs, 0 stale, 1 out of order, 0 non-finite; 1 restarted trials\n"),
            1)
      << log.text();
  EXPECT_EQ(log.count("plant states of other runs seen: run 'other' (1 state)\n"), 1) << log.text();
  EXPECT_EQ(log.count("iteration 0 committed (51 samples)"), 1);
}

TEST(ControllerNode, AnswersEveryStateOfTheCurrentTickAndTraces) {
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < r.n; ++i) ASSERT_TRUE(r.tick(i));
  auto tr = r.track.take();
  ASSERT_EQ(tr.size(), 5u);  // ticks 0, 10, 20, 30, 40
  EXPECT_EQ(tr[4].tick(), 40);
  EXPECT_EQ(r.node.phase(), Phase::Trial);
  r.node.on_state(r.state(r.n), r.clock.now);
  EXPECT_TRUE(r.cmd.sent_.empty());
  tr = r.track.take();
  ASSERT_EQ(tr.size(), 1u);  // the last tick (50 is also a multiple of 10: once)
  EXPECT_EQ(tr[0].tick(), r.n);
  // Never the summary or the chunks from on_state: they wait for on_timer.
  EXPECT_EQ(r.node.phase(), Phase::CommitPending);
  EXPECT_TRUE(r.node.has_pending_work());
  EXPECT_TRUE(r.summary.sent_.empty());
  EXPECT_TRUE(r.chunks.sent_.empty());
  r.node.on_timer(r.clock.now);
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_EQ(r.chunks.sent_.size(), 1u);  // 51 samples: one chunk of up to 500
  EXPECT_EQ(r.node.phase(), Phase::Committing);
}

TEST(ControllerNode, TraceEveryNTracesEveryNthTickAndTheLast) {
  ControllerConfig c = Rig::config();
  c.trace_every = 7;
  Rig r(small_scenario(), c);
  r.start_new_run();
  r.begin();
  r.run_trial();
  EXPECT_EQ(r.track.sent_.size(), 9u);  // 0, 7, ..., 49 and 50
}

TEST(ControllerNode, FiltersAndCountsPlantStates) {
  Rig r;
  r.start_new_run();
  r.node.on_state(r.state(0), r.clock.now);  // no trial yet: stale
  EXPECT_EQ(r.node.state_filter().count(Reject::Stale), 1);
  r.begin();
  ASSERT_TRUE(r.tick(0));
  r.node.on_state(r.state(1, "other"), r.clock.now);
  EXPECT_EQ(r.node.state_filter().count(Reject::ForeignRun), 1);
  PlantState bad = r.state(1);
  bad.x()[2] = std::numeric_limits<double>::infinity();
  r.node.on_state(bad, r.clock.now);
  bad = r.state(1);
  bad.x()[0] = std::nan("");
  r.node.on_state(bad, r.clock.now);
  EXPECT_EQ(r.node.state_filter().count(Reject::NonFinite), 2);
  PlantState old = r.state(1);
  old.attempt(r.node.attempt() + 1);  // another attempt
  r.node.on_state(old, r.clock.now);
  old = r.state(1);
  old.iteration(1);  // another iteration
  r.node.on_state(old, r.clock.now);
  EXPECT_EQ(r.node.state_filter().count(Reject::Stale), 3);
  r.node.on_state(r.state(0), r.clock.now);  // repeat
  r.node.on_state(r.state(2), r.clock.now);  // ahead
  EXPECT_EQ(r.node.state_filter().count(Reject::OutOfOrder), 2);
  EXPECT_TRUE(r.cmd.sent_.empty());  // none of them answered
  EXPECT_EQ(r.node.state_filter().summary(), "1 of other runs, 3 stale, 2 out of order, 2 non-finite");
  ASSERT_TRUE(r.tick(1));  // the trial goes on
}

// The trial `first` (iteration 0) has just been aborted for a restart: one ABORT of its attempt.
void expect_aborted_for_a_restart(Rig& r, const TrialCommand& first) {
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_ABORT);
  EXPECT_EQ(t[0].iteration(), 0);
  EXPECT_EQ(t[0].attempt(), first.attempt());
  EXPECT_EQ(r.node.restarts(), 1);
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
  EXPECT_TRUE(r.node.has_pending_work());
}

// ... then iteration 0 starts again with a new attempt, runs from tick 0 and is committed.
void expect_rerun_and_commit(Rig& r, const TrialCommand& first) {
  const TrialCommand again = r.begin();
  EXPECT_EQ(again.iteration(), 0);
  EXPECT_NE(again.attempt(), first.attempt());
  r.run_trial();
  r.node.on_timer(r.clock.now);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  ASSERT_EQ(r.node.take_results().size(), 1u);
}

TEST(ControllerNode, PlantTimeoutAbortsAndRestartsTheIterationWithANewAttempt) {
  Rig r;
  r.start_new_run();
  const TrialCommand first = r.begin();
  ASSERT_TRUE(r.tick(0));
  ASSERT_TRUE(r.tick(1));
  r.node.on_timer(r.clock.advance(2000ms));  // exactly the timeout: not yet
  EXPECT_TRUE(r.trial.sent_.empty());
  r.node.on_timer(r.clock.advance(1ms));
  expect_aborted_for_a_restart(r, first);
  // A late state of the aborted attempt is stale.
  PlantState late = r.state(2);
  r.node.on_state(late, r.clock.now);
  EXPECT_EQ(r.node.state_filter().count(Reject::Stale), 1);
  const TrialCommand again = r.begin();
  EXPECT_EQ(again.iteration(), 0);
  EXPECT_NE(again.attempt(), first.attempt());
  late.attempt(first.attempt());
  late.tick(0);
  r.node.on_state(late, r.clock.now);  // tick 0 of the old attempt: still stale
  EXPECT_EQ(r.node.state_filter().count(Reject::Stale), 2);
  EXPECT_TRUE(r.cmd.sent_.empty());
  r.run_trial();  // the iteration runs again from tick 0
  r.node.on_timer(r.clock.now);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  ASSERT_EQ(r.node.take_results().size(), 1u);
}

TEST(ControllerNode, ProgressResetsThePlantTimeout) {
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < 5; ++i) {
    r.node.on_timer(r.clock.advance(1500ms));
    ASSERT_TRUE(r.tick(i));
  }
  EXPECT_TRUE(r.trial.sent_.empty());
  EXPECT_EQ(r.node.restarts(), 0);
}

// A plant SIGKILLed and restarted mid-trial: the dead plant's state writer stays matched until
// its lease ends, the new one matches beside it (1 -> 2) while no state comes: the trial is
// restarted new_plant_settle after that, not after plant_timeout.
TEST(ControllerNode, ARestartedPlantRestartsTheTrialAfterTheSettle) {
  Rig r;
  r.start_new_run();
  const TrialCommand first = r.begin();
  ASSERT_TRUE(r.tick(0));
  ASSERT_TRUE(r.tick(1));
  r.node.on_timer(r.clock.advance(100ms));
  r.state_link.matched_ = 2;
  r.node.on_timer(r.clock.advance(100ms));  // seen here
  r.node.on_timer(r.clock.advance(299ms));
  EXPECT_TRUE(r.trial.sent_.empty());
  r.node.on_timer(r.clock.advance(1ms));
  expect_aborted_for_a_restart(r, first);
  expect_rerun_and_commit(r, first);
}

// Another robot's plant starting on the domain while this trial's states come: nothing happens,
// and a later pause of this plant waits out plant_timeout as before.
TEST(ControllerNode, APlantMatchingWhileStatesComeRestartsNothing) {
  Rig r;
  r.start_new_run();
  r.begin();
  ASSERT_TRUE(r.tick(0));
  r.state_link.matched_ = 2;
  r.node.on_timer(r.clock.advance(20ms));  // seen here
  r.clock.advance(1ms);
  ASSERT_TRUE(r.tick(1));
  r.node.on_timer(r.clock.advance(1000ms));
  r.node.on_timer(r.clock.advance(1000ms));
  EXPECT_TRUE(r.trial.sent_.empty());
  EXPECT_EQ(r.node.restarts(), 0);
  r.node.on_timer(r.clock.advance(1ms));  // plant_timeout after the last state
  EXPECT_EQ(r.trial.take().size(), 1u);
  EXPECT_EQ(r.node.restarts(), 1);
}

// A state far outside the constraint band: |eps1| >= kc at that tick.
TEST(ControllerNode, M1AbortSendsAbortAndCommitsTheAbortedTrial) {
  Rig r;
  r.start_new_run();
  const TrialCommand t0 = r.begin();
  ASSERT_TRUE(r.tick(0));
  ASSERT_TRUE(r.tick(1));
  PlantState s = r.state(2);
  s.x()[0] += 1.0;  // 1 rad off: far past kc = 0.07
  r.node.on_state(s, r.clock.now);
  EXPECT_TRUE(r.cmd.sent_.empty());
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_ABORT);
  EXPECT_EQ(t[0].attempt(), t0.attempt());
  EXPECT_EQ(r.node.phase(), Phase::CommitPending);
  r.node.on_timer(r.clock.now);
  ASSERT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_EQ(r.summary.sent_[0].abort_tick(), 2);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  const auto res = r.node.take_results();
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].abort_tick, 2);
  EXPECT_EQ(r.node.restarts(), 0);
}

// --- a plant of another run id ----------------------------------------------

TEST(ControllerNode, PlantStatesOfAnotherRunAreNamedAtOnceOncePerRun) {
  LogCapture log;
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < 3; ++i) r.node.on_state(r.state(i, "theirs"), r.clock.now);
  r.node.on_state(r.state(0, "third"), r.clock.now);
  EXPECT_EQ(log.count("plant state of run 'theirs' ignored: this controller runs 'r' (a plant on "
                      "domain 0 serves run 'theirs')"),
            1)
      << log.text();
  EXPECT_EQ(log.count("plant state of run 'third' ignored"), 1) << log.text();
  const auto& seen = r.node.foreign_plant_runs();
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen.at("theirs"), 3);
  EXPECT_EQ(seen.at("third"), 1);
  EXPECT_EQ(r.node.state_filter().count(Reject::ForeignRun), 4);
  EXPECT_TRUE(r.cmd.sent_.empty());
}

TEST(ControllerNode, ForeignRunIdsKeptAreBounded) {
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < 1000; ++i) r.node.on_state(r.state(0, "x" + std::to_string(i)), r.clock.now);
  EXPECT_EQ(r.node.foreign_plant_runs().size(), ControllerNode::kMaxForeignRuns);
  EXPECT_EQ(r.node.state_filter().count(Reject::ForeignRun), 1000);
}

TEST(ControllerNode, PlantTimeoutWithoutAStateSaysNoPlantAnswersAndNamesTheRunsSeen) {
  LogCapture log;
  Rig r;
  r.start_new_run();
  r.begin();
  r.node.on_timer(r.clock.advance(2001ms));
  EXPECT_EQ(log.count("no plant answers run 'r': no state of iteration 0 within 2000 ms of its "
                      "start (1 plant state writers matched on domain 0; no plant state of any "
                      "run seen)"),
            1)
      << log.text();
  r.trial.take();  // the ABORT
  r.begin();
  for (int i = 0; i < 49; ++i) r.node.on_state(r.state(i % 50, "theirs"), r.clock.now);
  r.node.on_timer(r.clock.advance(2001ms));
  EXPECT_EQ(log.count("no plant answers run 'r': no state of iteration 0 within 2000 ms of its "
                      "start (1 plant state writers matched on domain 0; plant states seen of run "
                      "'theirs' (49 states): a plant started with another --run-id?)"),
            1)
      << log.text();
  EXPECT_EQ(r.node.restarts(), 2);
  // Waiting for the plant names them too.
  r.state_link.matched_ = 0;
  r.node.on_timer(r.clock.now);
  EXPECT_EQ(log.count("waiting for the plant (fjm-plant --run-id r) on domain 0; plant states seen "
                      "of run 'theirs' (49 states)"),
            1)
      << log.text();
}

TEST(ControllerNode, PlantTimeoutAfterProgressDoesNotSayNoPlantAnswers) {
  LogCapture log;
  Rig r;
  r.start_new_run();
  r.begin();
  ASSERT_TRUE(r.tick(0));
  r.node.on_timer(r.clock.advance(2001ms));
  EXPECT_EQ(r.node.restarts(), 1);
  EXPECT_EQ(log.count("no plant answers"), 0) << log.text();
  EXPECT_EQ(log.count("no plant state for 2000 ms at tick 1 of iteration 0"), 1) << log.text();
}

// --- implausible plant states ---------------------------------------------

// The J of iteration 0 over a clean trial (the reference for the runs with a refused state).
double clean_j() {
  Rig r;
  r.start_new_run();
  r.begin();
  r.run_trial();
  r.node.on_timer(r.clock.now);
  return r.summary.sent_.at(0).J();
}

TEST(ControllerNode, ImplausibleStateIsRefusedAndTheIterationRestartedNeverStored) {
  LogCapture log;
  Rig r;
  r.start_new_run();
  const TrialCommand first = r.begin();
  ASSERT_TRUE(r.tick(0));
  ASSERT_TRUE(r.tick(1));
  PlantState s = r.state(2);
  s.x()[0] = 1e308;  // finite, but no robot link is there
  r.node.on_state(s, r.clock.now);
  EXPECT_TRUE(r.cmd.sent_.empty());  // not answered
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_ABORT);
  EXPECT_EQ(t[0].attempt(), first.attempt());
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
  EXPECT_EQ(r.node.restarts(), 1);
  EXPECT_EQ(r.node.implausible_states(), 1);
  EXPECT_EQ(r.node.state_filter().count(Reject::OutOfRange), 1);
  EXPECT_EQ(log.count("outside the plausible envelope (|q1|, |q2| <= 100 rad, |q1'|, |q2'| <= 10000 "
                      "rad/s; --max-angle, --max-velocity): rejected, the trial is aborted"),
            1)
      << log.text();
  EXPECT_TRUE(r.summary.sent_.empty());
  EXPECT_TRUE(r.chunks.sent_.empty());
  // The next START waits 200 ms (no spinning against a broken sensor).
  r.node.on_timer(r.clock.advance(199ms));
  EXPECT_TRUE(r.trial.sent_.empty());
  r.clock.advance(1ms);
  // The iteration runs again from tick 0; a second implausible state (a velocity) is counted and
  // restarts again, but logged only once at error level.
  r.begin();
  s = r.state(0);
  s.x()[3] = -2e4;
  r.node.on_state(s, r.clock.now);
  EXPECT_EQ(r.node.implausible_states(), 2);
  EXPECT_EQ(r.node.restarts(), 2);
  EXPECT_EQ(log.count("outside the plausible envelope"), 1);
  ASSERT_EQ(r.trial.take().size(), 1u);  // the ABORT
  r.clock.advance(200ms);
  const TrialCommand again = r.begin();
  EXPECT_EQ(again.iteration(), 0);
  r.run_trial();
  r.node.on_timer(r.clock.now);
  ASSERT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_EQ(r.summary.sent_[0].J(), clean_j());  // the refused states left no trace in J
  EXPECT_EQ(r.summary.sent_[0].abort_tick(), -1);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  ASSERT_EQ(r.node.take_results().size(), 1u);
}

TEST(ControllerNode, EnvelopeIsConfigurableAndItsBoundsAreIncluded) {
  ControllerConfig c = Rig::config();
  c.max_angle = 0.3;
  c.max_velocity = 0.6;
  Rig r(small_scenario(), c);
  r.start_new_run();
  r.begin();
  PlantState s = r.state(0);
  s.x() = {0.3, -0.6, -0.3, 0.6};  // on the bounds: plausible
  r.node.on_state(s, r.clock.now);
  EXPECT_EQ(r.cmd.take().size(), 1u);
  s = r.state(1);
  s.x()[2] = 0.31;
  r.node.on_state(s, r.clock.now);
  EXPECT_TRUE(r.cmd.sent_.empty());
  EXPECT_EQ(r.node.implausible_states(), 1);
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
}

TEST(ControllerNode, ImplausibleStateOfAStaleAttemptIsOnlyStale) {
  Rig r;
  r.start_new_run();
  r.begin();
  PlantState s = r.state(0);
  s.attempt(r.node.attempt() + 1);
  s.x()[0] = 1e308;
  r.node.on_state(s, r.clock.now);
  EXPECT_EQ(r.node.state_filter().count(Reject::Stale), 1);
  EXPECT_EQ(r.node.implausible_states(), 0);
  EXPECT_EQ(r.node.phase(), Phase::Trial);
  EXPECT_TRUE(r.trial.sent_.empty());
}

TEST(ControllerNode, InitialStateOutsideTheEnvelopeExitsWith2) {
  ControllerConfig c = Rig::config();
  c.max_angle = 0.1;  // the scenario starts at 0.2 rad
  Rig r(small_scenario(), c);
  r.start_new_run();
  ASSERT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitUsage);
  EXPECT_NE(r.node.message().find("initial state of iteration 0"), std::string::npos)
      << r.node.message();
  EXPECT_TRUE(r.trial.sent_.empty());
}

// --- commit gate ------------------------------------------------------------------------------

// Rig after one finished trial of iteration 0, its commit sent.
struct Committing : Rig {
  Committing() {
    start_new_run();
    begin();
    run_trial();
    node.on_timer(clock.now);
  }
  // The memory commits the (first copy of the) iteration: its figures come out.
  void confirm() {
    chunks.sent_.resize(1);
    node.on_committed(commit_of_sent(0), clock.now);
    EXPECT_EQ(node.take_results().size(), 1u);
  }
};

TEST(ControllerNode, CommitWithTheSameChecksumStartsTheNextIteration) {
  Committing r;
  ASSERT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_EQ(r.summary.sent_[0].iteration(), 0);
  EXPECT_EQ(r.summary.sent_[0].ticks(), r.n);
  const LearningCommitted c = r.commit_of_sent(0);
  EXPECT_TRUE(r.node.take_results().empty());
  r.node.on_committed(c, r.clock.now);
  const auto res = r.node.take_results();
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].iteration, 0);
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
  const TrialCommand t = r.begin();
  EXPECT_EQ(t.iteration(), 1);
  // A repeat of the commit of iteration 0 (after a resend) is ignored.
  r.node.on_committed(c, r.clock.now);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 1);
  EXPECT_FALSE(r.node.finished());
}

TEST(ControllerNode, CommitWithAnotherChecksumExitsWith5) {
  Committing r;
  LearningCommitted c = r.commit_of_sent(0);
  c.checksum(c.checksum() ^ 1);
  r.node.on_committed(c, r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("another checksum or sample count"), std::string::npos);
  EXPECT_TRUE(r.node.take_results().empty());
}

TEST(ControllerNode, CommitWithAnotherSampleCountExitsWith5) {
  Committing r;
  LearningCommitted c = r.commit_of_sent(0);
  c.samples(r.n);
  r.node.on_committed(c, r.clock.now);
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
}

TEST(ControllerNode, CommitNotOkExitsWith5) {
  Committing r;
  LearningCommitted c = r.commit_of_sent(0);
  c.ok(false);
  c.message("disk I/O error");
  r.node.on_committed(c, r.clock.now);
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
  EXPECT_NE(r.node.message().find("did not commit iteration 0: disk I/O error"), std::string::npos);
}

TEST(ControllerNode, CommitOfAnotherIterationOrRunIsIgnored) {
  Committing r;
  LearningCommitted c = r.commit_of_sent(0);
  c.iteration(1);
  r.node.on_committed(c, r.clock.now);
  c = r.commit_of_sent(0);
  c.run_id("other");
  r.node.on_committed(c, r.clock.now);
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  EXPECT_EQ(r.node.memory_filter().count(Reject::Stale), 1);
  EXPECT_EQ(r.node.memory_filter().count(Reject::ForeignRun), 1);
}

TEST(ControllerNode, NoCommitWithinTheTimeoutResendsEverything) {
  Committing r;
  r.node.on_timer(r.clock.advance(4999ms));
  EXPECT_EQ(r.chunks.sent_.size(), 1u);
  r.node.on_timer(r.clock.advance(1ms));  // the memory is matched: at once
  EXPECT_EQ(r.summary.sent_.size(), 2u);
  EXPECT_EQ(r.chunks.sent_.size(), 2u);
  EXPECT_EQ(r.summary.sent_[1].J(), r.summary.sent_[0].J());
  r.confirm();
}

TEST(ControllerNode, MemoryGoneWaitsAndResendsWhenBack) {
  Committing r;
  r.chunks.matched_ = 0;
  r.committed_link.matched_ = 0;
  r.node.on_timer(r.clock.advance(5000ms));
  EXPECT_EQ(r.node.phase(), Phase::Resending);
  for (int i = 0; i < 100; ++i) r.node.on_timer(r.clock.advance(100ms));
  EXPECT_EQ(r.summary.sent_.size(), 1u);  // nothing while no memory is there
  EXPECT_EQ(r.chunks.sent_.size(), 1u);
  EXPECT_FALSE(r.node.finished());
  r.chunks.matched_ = 1;
  r.node.on_timer(r.clock.advance(20ms));
  EXPECT_EQ(r.summary.sent_.size(), 1u);  // the commit reader is not matched yet
  r.committed_link.matched_ = 1;
  r.node.on_timer(r.clock.advance(20ms));
  EXPECT_EQ(r.summary.sent_.size(), 2u);
  EXPECT_EQ(r.chunks.sent_.size(), 2u);
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  // The new memory does not answer either: sent again after another timeout.
  r.node.on_timer(r.clock.advance(5000ms));
  EXPECT_EQ(r.chunks.sent_.size(), 3u);
  r.confirm();
}

// --- the trace is resent with the iteration ---------------------------------

void expect_same_trace(const std::vector<TrackingError>& a, const std::vector<TrackingError>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].iteration(), b[i].iteration());
    EXPECT_EQ(a[i].tick(), b[i].tick());
    EXPECT_EQ(a[i].e1(), b[i].e1());
    EXPECT_EQ(a[i].u(), b[i].u());
  }
}

// A restarted memory while a commit is awaited: the dead memory's reader stays matched until its
// lease ends, the new one's matches beside it (1 -> 2), and everything goes to it once it has had
// new_memory_settle to match this controller's writers, long before commit_timeout.
TEST(ControllerNode, AMemoryMatchedWhileCommittingGetsEverythingAfterTheSettle) {
  Committing r;
  const auto trace = r.track.take();
  r.node.on_timer(r.clock.advance(300ms));
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  r.chunks.matched_ = 2;  // the new memory's chunk reader
  r.node.on_timer(r.clock.advance(100ms));  // seen here
  r.node.on_timer(r.clock.advance(499ms));
  EXPECT_EQ(r.summary.sent_.size(), 1u);  // 499 ms after it was seen
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_EQ(r.summary.sent_.size(), 2u);
  EXPECT_EQ(r.chunks.sent_.size(), 2u);
  expect_same_trace(r.track.take(), trace);  // the trace first, as after a timeout
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  // The dead reader's lease ends (2 -> 1): not a new memory, nothing sent.
  r.chunks.matched_ = 1;
  for (int i = 0; i < 20; ++i) r.node.on_timer(r.clock.advance(100ms));
  EXPECT_EQ(r.summary.sent_.size(), 2u);
  r.confirm();
}

// The memory restarted during the trial: the new one missed the first trace rows (it waits for
// a resend instead of committing), so the first send is followed by the whole resend, trace
// first, new_memory_settle after the new memory matched.
TEST(ControllerNode, AMemoryMatchedDuringTheTrialGetsTheTraceAgainAfterTheSettle) {
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(r.tick(i));
  r.chunks.matched_ = 2;  // the dead memory and the new one
  r.node.on_timer(r.clock.advance(20ms));  // seen here
  for (int i = 20; i < r.n; ++i) ASSERT_TRUE(r.tick(i));
  r.node.on_state(r.state(r.n), r.clock.now);
  const auto trace = r.track.take();
  r.node.on_timer(r.clock.advance(100ms));  // the first send
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  ASSERT_EQ(r.summary.sent_.size(), 1u);
  r.node.on_timer(r.clock.advance(399ms));  // 499 ms after the match
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_TRUE(r.track.sent_.empty());
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_EQ(r.summary.sent_.size(), 2u);
  expect_same_trace(r.track.take(), trace);
  r.node.on_timer(r.clock.advance(1000ms));  // once per match
  EXPECT_EQ(r.summary.sent_.size(), 2u);
  r.chunks.sent_.resize(1);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  EXPECT_EQ(r.node.take_results().size(), 1u);
}

// A memory matched before the trial started had the whole trial: one send.
TEST(ControllerNode, AMemoryMatchedBeforeTheTrialGetsOneSend) {
  Rig r;
  r.start_new_run();
  r.chunks.matched_ = 2;
  r.node.on_timer(r.clock.advance(20ms));
  r.begin();
  r.run_trial();
  r.node.on_timer(r.clock.now);
  for (int i = 0; i < 40; ++i) r.node.on_timer(r.clock.advance(100ms));
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  EXPECT_EQ(r.node.phase(), Phase::Committing);
}

// The dead memory's lease ended before the new one came (1 -> 0 -> 1): the same, and the new
// memory's other readers must be matched too, as for any resend.
TEST(ControllerNode, AMemoryBackAfterTheLeaseGetsEverythingAfterTheSettle) {
  Committing r;
  r.chunks.matched_ = 0;
  r.committed_link.matched_ = 0;
  r.node.on_timer(r.clock.advance(3000ms));
  EXPECT_EQ(r.node.phase(), Phase::Committing);
  r.chunks.matched_ = 1;
  r.node.on_timer(r.clock.advance(100ms));
  r.node.on_timer(r.clock.advance(500ms));
  EXPECT_EQ(r.node.phase(), Phase::Resending);  // its commit reader is not matched yet
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  r.committed_link.matched_ = 1;
  r.node.on_timer(r.clock.advance(20ms));
  EXPECT_EQ(r.summary.sent_.size(), 2u);
  EXPECT_EQ(r.chunks.sent_.size(), 2u);
  r.confirm();
}

TEST(ControllerNode, ResendAfterAMemoryRestartPublishesTheTraceAgainBeforeTheCommit) {
  Committing r;
  const auto trace = r.track.take();
  ASSERT_EQ(trace.size(), 6u);  // ticks 0, 10, ..., 50
  EXPECT_EQ(r.node.trace().size(), 6u);
  r.chunks.matched_ = 0;  // the memory died
  r.committed_link.matched_ = 0;
  r.node.on_timer(r.clock.advance(5000ms));
  for (int i = 0; i < 10; ++i) r.node.on_timer(r.clock.advance(100ms));
  EXPECT_TRUE(r.track.sent_.empty());  // nothing while no memory is there
  r.chunks.matched_ = 1;  // a new memory
  r.committed_link.matched_ = 1;
  r.track.matched_ = 0;  // its trace reader not matched yet: wait for it too (a volatile topic)
  r.node.on_timer(r.clock.advance(20ms));
  EXPECT_TRUE(r.track.sent_.empty());
  EXPECT_EQ(r.summary.sent_.size(), 1u);
  r.track.matched_ = 1;
  r.node.on_timer(r.clock.advance(20ms));
  ASSERT_EQ(r.summary.sent_.size(), 2u);
  expect_same_trace(r.track.take(), trace);
  r.confirm();
}

TEST(ControllerNode, ResendAfterTheCommitTimeoutPublishesTheTraceAgain) {
  Committing r;
  const auto trace = r.track.take();
  r.node.on_timer(r.clock.advance(5000ms));
  ASSERT_EQ(r.summary.sent_.size(), 2u);
  expect_same_trace(r.track.take(), trace);
  r.node.on_timer(r.clock.advance(5000ms));  // and at every further resend
  ASSERT_EQ(r.summary.sent_.size(), 3u);
  expect_same_trace(r.track.take(), trace);
  r.confirm();
}

// Only the trace of the attempt that is committed (a restarted trial's rows are not resent).
TEST(ControllerNode, ResentTraceIsTheCommittedAttemptsOnly) {
  Rig r;
  r.start_new_run();
  r.begin();
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(r.tick(i));  // traces ticks 0 and 10
  r.node.on_timer(r.clock.advance(2001ms));              // plant timeout: restart
  r.trial.take();
  r.begin();
  r.track.take();
  r.run_trial();
  const auto trace = r.track.take();
  ASSERT_EQ(trace.size(), 6u);
  r.node.on_timer(r.clock.now);
  r.node.on_timer(r.clock.advance(5000ms));
  expect_same_trace(r.track.take(), trace);
}

TEST(ControllerNode, LateCommitWhileWaitingForAMemoryIsAccepted) {
  Committing r;
  r.chunks.matched_ = 0;
  r.node.on_timer(r.clock.advance(5001ms));
  ASSERT_EQ(r.node.phase(), Phase::Resending);
  r.node.on_committed(r.commit_of_sent(0), r.clock.now);
  EXPECT_EQ(r.node.take_results().size(), 1u);
  EXPECT_EQ(r.node.phase(), Phase::WaitingPlant);
}

// --- end --------------------------------------------------------------------------------------

TEST(ControllerNode, StopAfterTheLastIterationAndExit0) {
  ControllerConfig c = Rig::config();
  c.iterations = 2;  // --iterations overrides the scenario's 3
  Rig r(small_scenario(), c);
  r.start_new_run();
  std::uint32_t attempts[2];
  for (int k = 0; k < 2; ++k) {
    attempts[k] = r.begin().attempt();
    r.run_trial();
    EXPECT_FALSE(r.node.finished());
    r.node.on_timer(r.clock.now);
    r.node.on_committed(r.commit_of_sent(k), r.clock.now);
    r.chunks.sent_.clear();
  }
  EXPECT_NE(attempts[0], attempts[1]);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitOk);
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_STOP);
  EXPECT_EQ(t[0].iteration(), 2);
  const auto res = r.node.take_results();
  ASSERT_EQ(res.size(), 2u);
  EXPECT_EQ(res[1].iteration, 1);
}

TEST(ControllerNode, InterruptDuringATrialAbortsAndExits130) {
  Rig r;
  r.start_new_run();
  const TrialCommand t0 = r.begin();
  ASSERT_TRUE(r.tick(0));
  r.node.interrupt(r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitInterrupted);
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_ABORT);
  EXPECT_EQ(t[0].attempt(), t0.attempt());
  r.node.on_state(r.state(1), r.clock.now);  // nothing answered after the end
  EXPECT_TRUE(r.cmd.sent_.empty());
}

TEST(ControllerNode, InterruptWhileWaitingExits130WithoutAbort) {
  Rig r;
  r.node.start(r.clock.now);
  r.node.interrupt(r.clock.now);
  EXPECT_EQ(r.node.exit_code(), kExitInterrupted);
  EXPECT_TRUE(r.trial.sent_.empty());
}

// Learning gains of 1.7e308 (finite, valid for the loader; every plant state
// plausible) overflow the estimates at tick 2, the control is not finite. The trial ends there:
// no such command to the plant, the plant is told to abort, nothing of the iteration goes to the
// memory, and the run ends with kExitError and the one line (no restart: the same numbers would
// come again).
TEST(ControllerNode, NonFiniteNumbersEndTheRunWithExit1AndCommitNothing) {
  Scenario sc = small_scenario();
  sc.controller.eta = 1.7e308;
  sc.controller.beta = 1.7e308;
  Rig r(sc);
  r.start_new_run();
  const TrialCommand t0 = r.begin();
  ASSERT_TRUE(r.tick(0));
  ASSERT_TRUE(r.tick(1));
  EXPECT_FALSE(r.tick(2));  // no command for tick 2
  EXPECT_TRUE(r.cmd.sent_.empty());  // no NaN control sent
  r.node.on_timer(r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitError);
  EXPECT_EQ(r.node.message().rfind("iteration 0: non-finite numbers from tick 2 (", 0), 0u)
      << r.node.message();
  EXPECT_NE(r.node.message().find("): the run is invalid"), std::string::npos) << r.node.message();
  auto t = r.trial.take();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].command(), TRIAL_ABORT);
  EXPECT_EQ(t[0].attempt(), t0.attempt());
  EXPECT_TRUE(r.summary.sent_.empty());
  EXPECT_TRUE(r.chunks.sent_.empty());
  EXPECT_TRUE(r.node.take_results().empty());
  EXPECT_EQ(r.node.restarts(), 0);
  r.node.on_timer(r.clock.advance(10000ms));  // no restart after the plant timeout either
  EXPECT_TRUE(r.trial.take().empty());
  EXPECT_EQ(r.node.restarts(), 0);
}

}  // namespace

// --- the learned model state (controller.model_adaptation) ------------------------------

// The small scenario with a wrong nominal model (M 10% low) and a fast identifier (w = 2000 rad/s:
// RLS from tick 25 on, inside the 50-tick trial).
Scenario adapting_scenario() {
  Scenario sc = small_scenario(3);
  sc.model.M = 0.9 * sc.plant.M;
  ModelAdaptation ma;
  ma.filter_bandwidth = 2000;
  sc.controller.model_adaptation = ma;
  validate(sc);
  return sc;
}

TEST(ControllerNode, ModelStateIsSentWithTheLearningAndCoveredByTheCommitChecksum) {
  Rig r(adapting_scenario());
  r.start_new_run();
  r.begin();
  r.run_trial();
  r.node.on_timer(r.clock.now);
  protocol::ChunkAssembler as("r", 0, r.n);
  for (const auto& c : r.chunks.sent_) {
    EXPECT_EQ(c.model().size(), std::size_t(kModelStateDim));
    as.add(c);
  }
  ASSERT_TRUE(as.complete());
  const auto& m = as.trajectory().model;
  ASSERT_EQ(m.size(), std::size_t(kModelStateDim));
  EXPECT_NE(m[1], r.sc.model.MgL_over_I());  // the identifier moved b from the nominal value
  // A memory that lost the model state answers another checksum: the commit gate refuses it.
  LearningTrajectory lost = as.trajectory();
  lost.model.clear();
  LearningCommitted c = r.commit_of_sent(0);
  ASSERT_NE(c.checksum(), fjm::checksum(lost));
  c.checksum(fjm::checksum(lost));
  r.node.on_committed(c, r.clock.now);
  EXPECT_TRUE(r.node.finished());
  EXPECT_EQ(r.node.exit_code(), kExitMemoryError);
}

TEST(ControllerNode, ResumeRestoresTheModelStateBitIdentically) {
  const Scenario sc = adapting_scenario();
  // In process: iterations 0 and 1 of one Controller.
  Controller ctrl(sc);
  PlantSimulator p(sc.plant, sc.timing.dt);
  const int n = sc.timing.ticks();
  auto run = [&](int k, const LearningTrajectory* prev) {
    p.reset(initial_state_for_iteration(sc.plant, k));
    ctrl.begin_iteration(k, prev);
    for (int i = 0; i <= n; ++i) {
      const TickOutput o = ctrl.step(i, p.state());
      if (i < n) p.step(o.u);
    }
    return ctrl.figures();
  };
  run(0, nullptr);
  const LearningTrajectory lt0 = ctrl.learning();
  ASSERT_EQ(lt0.model.size(), std::size_t(kModelStateDim));
  const IterationFigures want = run(1, &lt0);
  const LearningTrajectory want_lt = ctrl.learning();
  // Without the model state the next iteration differs (the test can fail).
  LearningTrajectory no_model = lt0;
  no_model.model.clear();
  const IterationFigures other = run(1, &no_model);
  EXPECT_NE(fjm::checksum(ctrl.learning()), fjm::checksum(want_lt));

  // The node resumed after iteration 0 from the stored chunks.
  Rig r(sc);
  r.node.start(r.clock.now);
  r.node.on_reply(r.reply(RESUME_RESUME, 0, 1), r.clock.now);
  for (const auto& c : protocol::to_chunks("r", lt0)) r.node.on_restore(c, r.clock.now);
  ASSERT_TRUE(r.node.resumed());
  EXPECT_EQ(r.node.previous().model, lt0.model);
  r.begin();
  r.run_trial();
  r.node.on_timer(r.clock.now);
  const LearningCommitted c = r.commit_of_sent(1);
  EXPECT_EQ(c.checksum(), fjm::checksum(want_lt));  // theta, delta and the model state
  r.node.on_committed(c, r.clock.now);
  const auto res = r.node.take_results();
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].J, want.J);
  EXPECT_EQ(res[0].delta_T, want.delta_T);
  EXPECT_EQ(res[0].theta_T, want.theta_T);
  (void)other;
}

namespace {

// --- a hung DDS-Security handshake (ControllerConfig::handshake_stall) -------------------------

struct FakeHandshakes : fjm::nodes::Handshakes {
  std::optional<TimePoint> since;
  std::optional<TimePoint> oldest_pending() const override { return since; }
};

ControllerConfig with_stall(std::chrono::milliseconds stall) {
  ControllerConfig c = Rig::config();
  c.handshake_stall = stall;
  return c;
}

TEST(ControllerNodeHandshake, APendingHandshakeWhileTheMemoryIsMissingAsksForANewParticipant) {
  LogCapture log;
  Rig r(small_scenario(), with_stall(3000ms));
  FakeHandshakes h;
  r.node.watch_handshakes(h);
  r.chunks.matched_ = 0;  // the memory not (fully) seen
  r.node.start(r.clock.now);
  h.since = r.clock.now;
  r.node.on_timer(r.clock.advance(2999ms));
  EXPECT_FALSE(r.node.finished());
  r.node.on_timer(r.clock.advance(1ms));
  ASSERT_TRUE(r.node.finished());
  EXPECT_TRUE(r.node.wants_new_participant());
  EXPECT_EQ(log.count("a DDS-Security handshake has been pending for 3.0 s while waiting for the "
                      "learning memory"),
            1)
      << log.text();
  EXPECT_TRUE(r.req.sent_.empty());
  EXPECT_TRUE(r.trial.sent_.empty());
}

TEST(ControllerNodeHandshake, OffWithoutAStallTimeOrAPortOrAPendingPeer) {
  for (int variant = 0; variant < 3; ++variant) {
    Rig r(small_scenario(), with_stall(variant == 0 ? 0ms : 3000ms));
    FakeHandshakes h;
    if (variant != 1) r.node.watch_handshakes(h);  // variant 1: no port
    if (variant != 2) h.since = r.clock.now;       // variant 2: nothing pending
    r.chunks.matched_ = 0;
    r.node.start(r.clock.now);
    r.node.on_timer(r.clock.advance(9000ms));
    EXPECT_FALSE(r.node.finished()) << variant;
    r.node.on_timer(r.clock.advance(1001ms));  // the memory timeout, as without the watch
    EXPECT_TRUE(r.node.finished()) << variant;
    EXPECT_FALSE(r.node.wants_new_participant()) << variant;
    EXPECT_EQ(r.node.exit_code(), kExitNoMemory) << variant;
  }
}

TEST(ControllerNodeHandshake, AMatchedMemoryOrPlantIsUsedWhateverIsPending) {
  Rig r(small_scenario(), with_stall(3000ms));
  FakeHandshakes h;
  r.node.watch_handshakes(h);
  h.since = r.clock.now - 60000ms;  // another peer (a foreign one, say) pending for a minute
  r.start_new_run();                // the memory is matched: the request goes out, the run starts
  EXPECT_FALSE(r.node.wants_new_participant());
  EXPECT_EQ(r.begin().iteration(), 0);  // the plant is matched: the trial starts
  EXPECT_FALSE(r.node.wants_new_participant());
}

TEST(ControllerNodeHandshake, APendingHandshakeWhileThePlantIsMissingAsksForANewParticipant) {
  LogCapture log;
  Rig r(small_scenario(), with_stall(3000ms));
  FakeHandshakes h;
  r.node.watch_handshakes(h);
  r.state_link.matched_ = 0;
  r.start_new_run();
  ASSERT_EQ(r.node.phase(), Phase::WaitingPlant);
  h.since = r.clock.now;
  r.node.on_timer(r.clock.advance(2000ms));
  EXPECT_FALSE(r.node.finished());
  r.node.on_timer(r.clock.advance(1000ms));
  ASSERT_TRUE(r.node.finished());
  EXPECT_TRUE(r.node.wants_new_participant());
  EXPECT_TRUE(r.node.resumed());  // the caller then never starts the run afresh (--new-run)
  EXPECT_EQ(log.count("while waiting for the plant"), 1) << log.text();
  EXPECT_TRUE(r.trial.sent_.empty());
}

// The plant matched is another run's (it ignores this run's START): no state comes within
// plant_timeout, and a handshake is hanging (perhaps with this run's plant): a new participant
// instead of another trial, the trial aborted first.
TEST(ControllerNodeHandshake, ATrialWithoutAnyStateAndAPendingHandshakeAsksForANewParticipant) {
  Rig r(small_scenario(), with_stall(3000ms));
  FakeHandshakes h;
  r.node.watch_handshakes(h);
  r.start_new_run();
  h.since = r.clock.now;
  EXPECT_EQ(r.begin().iteration(), 0);
  r.node.on_timer(r.clock.advance(2001ms));  // plant_timeout, but the handshake is 2 s old
  EXPECT_FALSE(r.node.finished());
  EXPECT_EQ(r.node.restarts(), 1);
  ASSERT_EQ(r.trial.take().back().command(), TRIAL_ABORT);
  EXPECT_EQ(r.begin().iteration(), 0);
  r.node.on_timer(r.clock.advance(2001ms));  // 4 s: the handshake hangs
  ASSERT_TRUE(r.node.finished());
  EXPECT_TRUE(r.node.wants_new_participant());
  EXPECT_EQ(r.node.restarts(), 1);
  EXPECT_EQ(r.trial.take().back().command(), TRIAL_ABORT);
}

// One plant per trial: the participant of a trial's first state owns the trial; states of
// another participant (a second plant with a valid identity on the run) are refused, counted and
// named once, not counted as out of order; a new attempt may come from another plant (a
// restarted one).
TEST(ControllerNode, StatesOfASecondPlantParticipantAreRefusedAndNamed) {
  LogCapture log;
  Rig r;
  r.start_new_run();
  r.begin();
  Source a, b;
  a.known = b.known = true;
  a.prefix[11] = 0xa;
  b.prefix[11] = 0xb;
  {
    SampleSourceScope s(a);
    ASSERT_TRUE(r.tick(0));
    ASSERT_TRUE(r.tick(1));
  }
  {
    SampleSourceScope s(b);
    EXPECT_FALSE(r.tick(2));
    EXPECT_FALSE(r.tick(1));
  }
  {
    SampleSourceScope s(a);
    ASSERT_TRUE(r.tick(2));
  }
  EXPECT_EQ(r.node.plant_writers().refused(), 2);
  EXPECT_EQ(r.node.state_filter().count(Reject::OutOfOrder), 0);
  EXPECT_EQ(log.count("state of tick 2 of run 'r' from participant "
                      "00.00.00.00.00.00.00.00.00.00.00.0b ignored: this trial's plant is "
                      "participant 00.00.00.00.00.00.00.00.00.00.00.0a (a second plant on the run?)"),
            1)
      << log.text();
  r.node.on_timer(r.clock.advance(2001ms));  // plant timeout: ABORT, a new attempt
  ASSERT_EQ(r.trial.take().size(), 1u);
  r.begin();
  {
    SampleSourceScope s(b);  // the new attempt's first state: b owns it
    ASSERT_TRUE(r.tick(0));
  }
  {
    SampleSourceScope s(a);
    EXPECT_FALSE(r.tick(1));
  }
  EXPECT_EQ(r.node.plant_writers().refused(), 3);
}

}  // namespace

}  // namespace fjm::nodes
