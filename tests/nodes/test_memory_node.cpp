// fjm::nodes::MemoryNode driven through the port's test doubles: a real SQLite file in a
// temporary directory per test, fake outboxes, a manual clock. No DDS, no process, no sleeping.
// And fjm::app::SerialWorker, the one thread of fjm-memory's wiring that feeds the node.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "log_capture.hpp"
#include "learning_samples.hpp"
#include "scenario_text.hpp"
#include "temp_dir.hpp"

#include "fjm.h"
#include "fjm/core/learning_trajectory.hpp"
#include "fjm/nodes/memory_node.hpp"
#include "fjm/nodes/testing.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/store/store.hpp"
// The wiring's worker: header-only in common/app; test_nodes does not link fjm_app.
#include "fjm/app/serial_worker.hpp"

namespace fjm::nodes {
namespace {

namespace fp = fjm::protocol;
using namespace std::chrono_literals;
using testing::FakeOutbox;
using testing::ManualClock;

constexpr int kN = 100;          // ticks 0..100 (T = 0.1 s, dt = 1 ms)
constexpr int kChunkTicks = 40;  // 3 chunks per iteration

std::string scenario_text(double c1,
                          const char* timing = "{T: 0.1, dt: 0.001, Ts: 0.09, iterations: 5}") {
  return fjm::testing::m1_scenario_text("node-test", c1, timing);
}
using fjm::testing::hash_of;

LearningTrajectory make_lt(int k, int n = kN) { return fjm::testing::learning_samples(k, n); }
IterationFigures make_figures(int k) { return fjm::testing::iteration_figures(k); }

TrackingError trace_at(const std::string& run, int k, int tick) {
  TrackingSample s{};
  s.tick = tick;
  s.t = tick * 0.001;
  s.e1 = 0.01 * tick;
  s.u = s.u_sat = 1.0;
  return fp::to_tracking_error(run, k, s);
}

// Ticks 0, every, 2 every, ... and the final tick (as the controller sends them).
std::vector<TrackingError> trace(const std::string& run, int k, int last_tick, int every = 10) {
  std::vector<TrackingError> out;
  for (int i = 0; i <= last_tick; i += every) out.push_back(trace_at(run, k, i));
  if (out.back().tick() != last_tick) out.push_back(trace_at(run, k, last_tick));
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

class MemoryNodeTest : public ::testing::Test {
 protected:
  MemoryNodeTest() { make_node(); }

  void make_node(MemoryNode::Options o = {}) {
    node = std::make_unique<MemoryNode>(store, reply, restore, committed, o);
  }

  ResumeRequest request(const std::string& run, const std::string& text, const std::string& h,
                        std::uint64_t id = 0, bool new_run = false) {
    ResumeRequest r;
    r.run_id(run);
    r.request_id(id ? id : next_id++);
    r.scenario_hash(h);
    r.scenario_yaml(text);
    r.new_run(new_run);
    return r;
  }
  // One request, answered at once (the reader is matched): its reply.
  ResumeReply resume(const std::string& run, const std::string& text, const std::string& h,
                     std::uint64_t id = 0, bool new_run = false) {
    node->handle(request(run, text, h, id, new_run), clock.now);
    auto sent = reply.take();
    EXPECT_EQ(sent.size(), 1u);
    return sent.empty() ? ResumeReply{} : sent.back();
  }

  void summary(const std::string& run, const IterationFigures& f) {
    node->handle(fp::to_summary(run, f, kN + 1, 0.25), clock.now);
  }
  void chunks(const std::string& run, const LearningTrajectory& lt) {
    for (const auto& c : fp::to_chunks(run, lt, kChunkTicks)) node->handle(c, clock.now);
  }
  void traces(const std::vector<TrackingError>& rows) {
    for (const auto& e : rows) node->handle(e, clock.now);
  }
  // Summary, learning chunks and the whole trace of iteration k.
  void iteration(const std::string& run, const LearningTrajectory& lt) {
    traces(trace(run, lt.iteration, kN));
    summary(run, make_figures(lt.iteration));
    chunks(run, lt);
  }
  // The one LearningCommitted published since the last call.
  LearningCommitted one_commit() {
    auto sent = committed.take();
    EXPECT_EQ(sent.size(), 1u);
    return sent.empty() ? LearningCommitted{} : sent.back();
  }
  long long rows(const std::string& run, int k) {
    return static_cast<long long>(store.load_traces(run, k).size());
  }

  fjm::testing::TempDir dir{"fjm_memory_node"};
  LearningStore store{dir.file("h.db"), false, Durability::Normal};
  FakeOutbox<ResumeReply> reply;
  FakeOutbox<LearningChunk> restore;
  FakeOutbox<LearningCommitted> committed;
  ManualClock clock;
  std::unique_ptr<MemoryNode> node;
  std::uint64_t next_id = 1000;
  const std::string yaml = scenario_text(2.0);
  const std::string hash = hash_of(yaml);
};

// ---- resume -----------------------------------------------------------------------------------

TEST_F(MemoryNodeTest, NewRunIsCreatedAndAnswered) {
  const auto r = resume("a", yaml, hash, 7);
  EXPECT_EQ(r.status(), RESUME_NEW_RUN);
  EXPECT_EQ(r.request_id(), 7u);
  EXPECT_EQ(r.run_id().to_string(), "a");
  EXPECT_EQ(r.next_iteration(), 0);
  EXPECT_EQ(r.last_iteration(), -1);
  EXPECT_EQ(r.n_ticks(), kN);
  EXPECT_EQ(r.message().to_string(), "new run");
  const auto info = store.find_run("a");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->scenario_hash, hash);
  EXPECT_EQ(info->n_ticks, kN);
  EXPECT_EQ(info->method, "M1");
  EXPECT_EQ(info->scenario_name, "node-test");
  EXPECT_TRUE(restore.sent_.empty());
  EXPECT_EQ(node->totals().requests, 1);
}

TEST_F(MemoryNodeTest, ResumeSendsTheLastCommittedTrajectoryAsRestoreChunks) {
  ASSERT_EQ(resume("a", yaml, hash).status(), RESUME_NEW_RUN);
  // A resume before any commit: RESUME with nothing to restore.
  auto r = resume("a", yaml, hash);
  EXPECT_EQ(r.status(), RESUME_RESUME);
  EXPECT_EQ(r.last_iteration(), -1);
  EXPECT_EQ(r.next_iteration(), 0);
  EXPECT_EQ(r.message().to_string(), "resuming: no iteration committed yet");
  EXPECT_TRUE(restore.sent_.empty());

  const auto lt0 = make_lt(0), lt1 = make_lt(1);
  iteration("a", lt0);
  iteration("a", lt1);
  ASSERT_EQ(committed.take().size(), 2u);

  r = resume("a", yaml, hash);
  EXPECT_EQ(r.status(), RESUME_RESUME);
  EXPECT_EQ(r.last_iteration(), 1);
  EXPECT_EQ(r.next_iteration(), 2);
  EXPECT_EQ(r.n_ticks(), kN);
  EXPECT_EQ(r.message().to_string(), "resuming after iteration 1");
  const auto sent = restore.take();
  ASSERT_EQ(sent.size(), std::size_t((kN + 1 + fp::kChunkTicks - 1) / fp::kChunkTicks));
  fp::ChunkAssembler back("a", 1, kN);
  for (const auto& c : sent) EXPECT_EQ(back.add(c), fp::ChunkAssembler::Added::Ok);
  ASSERT_TRUE(back.complete());
  EXPECT_TRUE(same_bits(back.trajectory().theta, lt1.theta));
  EXPECT_TRUE(same_bits(back.trajectory().delta, lt1.delta));
  EXPECT_EQ(fjm::checksum(back.trajectory()), fjm::checksum(lt1));
}

TEST_F(MemoryNodeTest, RefusalsCreateNothing) {
  ASSERT_EQ(resume("a", yaml, hash).status(), RESUME_NEW_RUN);
  const std::string yaml2 = scenario_text(3.0);
  const std::string hash2 = hash_of(yaml2);
  ASSERT_NE(hash2, hash);

  auto r = resume("a", yaml2, hash2);  // another scenario under the same id
  EXPECT_EQ(r.status(), RESUME_REFUSED);
  EXPECT_EQ(r.message().to_string(), "run 'a' was stored with scenario " + hash +
                                         " (node-test), not " + hash2 +
                                         "; use --new-run or another --run-id");
  r = resume("b", yaml2, hash);  // text and hash disagree
  EXPECT_EQ(r.status(), RESUME_REFUSED);
  EXPECT_EQ(r.message().to_string().rfind("scenario text and hash disagree (the text hashes to " +
                                              hash2 + ", the request says " + hash + ")",
                                          0),
            0u)
      << r.message().to_string();
  r = resume("c", "plant: [1, 2", hash);  // not a scenario
  EXPECT_EQ(r.status(), RESUME_REFUSED);
  EXPECT_FALSE(r.message().to_string().empty());
  r = resume("", yaml, hash);
  EXPECT_EQ(r.status(), RESUME_REFUSED);
  EXPECT_EQ(r.message().to_string(), "empty run id");
  EXPECT_EQ(r.next_iteration(), 0);
  EXPECT_EQ(r.last_iteration(), -1);
  EXPECT_EQ(store.runs().size(), 1u);
  EXPECT_EQ(node->totals().requests, 5);
}

TEST_F(MemoryNodeTest, NewRunArchivesThePreviousHistoryWhichIsNeverResumed) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());

  // new_run with a text that does not match its hash: refused, nothing archived.
  const std::string yaml2 = scenario_text(3.0);
  EXPECT_EQ(resume("r", yaml2, hash, 0, true).status(), RESUME_REFUSED);
  EXPECT_EQ(store.runs().size(), 1u);
  EXPECT_EQ(store.last_committed("r"), 0);

  const auto r = resume("r", yaml2, hash_of(yaml2), 0, true);
  EXPECT_EQ(r.status(), RESUME_NEW_RUN) << r.message().to_string();
  EXPECT_EQ(r.next_iteration(), 0);
  const std::string msg = r.message().to_string();
  ASSERT_EQ(msg.rfind("previous history archived as r@archived-", 0), 0u) << msg;
  const std::string archived = msg.substr(std::strlen("previous history archived as "));
  const auto info = store.find_run(archived);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->archived_from.value_or(""), "r");
  EXPECT_EQ(store.counts(archived).learning, kN + 1);
  EXPECT_EQ(store.last_committed("r"), -1);
  EXPECT_EQ(store.find_run("r")->scenario_hash, hash_of(yaml2));

  const auto refused = resume(archived, yaml, hash);
  EXPECT_EQ(refused.status(), RESUME_REFUSED);
  EXPECT_EQ(refused.message().to_string(),
            "run '" + archived + "' is the archived history of 'r'; it is not resumed");

  // The new run starts at 0.
  iteration("r", make_lt(0));
  const auto c = one_commit();
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(store.last_committed("r"), 0);
}

TEST_F(MemoryNodeTest, RepeatedRequestIsAnsweredAgainWithoutActingTwice) {
  const auto first = resume("r", yaml, hash, 42, /*new_run=*/true);
  ASSERT_EQ(first.status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());

  // The same request (its reply was lost): the same answer, no second archive or creation.
  const auto again = resume("r", yaml, hash, 42, true);
  EXPECT_EQ(again.status(), RESUME_NEW_RUN);
  EXPECT_EQ(again.request_id(), 42u);
  EXPECT_EQ(again.message().to_string(), "new run");
  EXPECT_EQ(store.runs().size(), 1u);
  EXPECT_EQ(store.last_committed("r"), 0);

  // A refused request repeated: refused again.
  const auto bad = resume("x", yaml, "0000000000000000", 43);
  const auto bad_again = resume("x", yaml, "0000000000000000", 43);
  EXPECT_EQ(bad.status(), RESUME_REFUSED);
  EXPECT_EQ(bad_again.status(), RESUME_REFUSED);
  EXPECT_EQ(bad_again.message().to_string(), bad.message().to_string());

  // A RESUME repeated: the restore chunks again.
  ASSERT_EQ(resume("r", yaml, hash, 44).status(), RESUME_RESUME);
  const auto chunks1 = restore.take();
  ASSERT_FALSE(chunks1.empty());
  EXPECT_EQ(resume("r", yaml, hash, 44).status(), RESUME_RESUME);
  EXPECT_EQ(restore.take().size(), chunks1.size());

  // Another request id acts again: new_run now archives.
  const auto fresh = resume("r", yaml, hash, 45, true);
  EXPECT_EQ(fresh.status(), RESUME_NEW_RUN);
  EXPECT_EQ(fresh.message().to_string().rfind("previous history archived as", 0), 0u);
  EXPECT_EQ(store.runs().size(), 2u);
}

// controller.on_abort: last_completed: the resume hands back the last committed iteration that
// did not abort (the summaries' abort_tick), or nothing when none completed; next_iteration is
// still the last committed + 1. Without the option (the same history): the last committed one.
TEST_F(MemoryNodeTest, ResumeWithOnAbortLastCompletedRestoresTheLastCompletedIteration) {
  Scenario sc = parse_scenario(yaml);
  sc.controller.on_abort = OnAbort::LastCompleted;
  const std::string text = scenario_to_yaml(sc), h = hash_of(text);
  ASSERT_NE(text.find("on_abort: last_completed"), std::string::npos);
  auto commit = [&](const std::string& run, int k, bool aborted) {
    IterationFigures f = make_figures(k);
    if (aborted) {
      f.violated = true;
      f.abort_tick = 50;
    }
    traces(trace(run, k, aborted ? 50 : kN));
    node->handle(fp::to_summary(run, f, kN + 1, 0.25), clock.now);
    chunks(run, make_lt(k));
    const auto c = one_commit();
    ASSERT_TRUE(c.ok()) << c.message().to_string();
  };
  for (const char* run : {"last", "hold"}) {
    const bool opt = std::string(run) == "last";
    ASSERT_EQ(resume(run, opt ? text : yaml, opt ? h : hash).status(), RESUME_NEW_RUN);
    commit(run, 0, false);
    commit(run, 1, true);
    commit(run, 2, true);
    restore.take();
    const auto r = resume(run, opt ? text : yaml, opt ? h : hash);
    EXPECT_EQ(r.status(), RESUME_RESUME);
    EXPECT_EQ(r.next_iteration(), 3);
    EXPECT_EQ(r.last_iteration(), opt ? 0 : 2) << run;
    const auto sent = restore.take();
    ASSERT_FALSE(sent.empty());
    for (const auto& c : sent) EXPECT_EQ(c.iteration(), opt ? 0 : 2);
    fp::ChunkAssembler a(run, opt ? 0 : 2, kN);
    for (const auto& c : sent) a.add(c, nullptr);
    ASSERT_TRUE(a.complete());
    const auto lt = a.take();
    EXPECT_TRUE(same_bits(lt.theta, make_lt(opt ? 0 : 2).theta));
    if (opt) {
      EXPECT_NE(r.message().to_string().find("learning from iteration 0"), std::string::npos)
          << r.message().to_string();
    }
  }
  // None completed: RESUME with nothing to restore, the next iteration learns from zero.
  ASSERT_EQ(resume("none", text, h).status(), RESUME_NEW_RUN);
  commit("none", 0, true);
  restore.take();
  const auto r = resume("none", text, h);
  EXPECT_EQ(r.status(), RESUME_RESUME);
  EXPECT_EQ(r.last_iteration(), -1);
  EXPECT_EQ(r.next_iteration(), 1);
  EXPECT_TRUE(restore.take().empty());
}

TEST_F(MemoryNodeTest, ResumeWhoseTrajectoryCannotBeLoadedIsRefused) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  ASSERT_EQ(resume("r", yaml, hash, 9).status(), RESUME_RESUME);
  ASSERT_FALSE(restore.take().empty());
  // Another writer of the file archives the run behind the node's back: the repeated request's
  // RESUME cannot be followed by its trajectory, so it is not sent.
  {
    LearningStore other(store.path());
    other.archive_run("r");
  }
  const auto r = resume("r", yaml, hash, 9);
  EXPECT_EQ(r.status(), RESUME_REFUSED);
  EXPECT_EQ(r.message().to_string().rfind("cannot restore iteration 0: ", 0), 0u)
      << r.message().to_string();
  EXPECT_TRUE(restore.sent_.empty());
}

TEST_F(MemoryNodeTest, ResumeRequestDropsWhatWasBufferedForTheRun) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto lt0 = make_lt(0);
  auto cs = fp::to_chunks("r", lt0, kChunkTicks);
  summary("r", make_figures(0));
  node->handle(cs[0], clock.now);
  EXPECT_EQ(node->pending(), 1u);
  // The controller restarted: what the dead one sent is dropped.
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_RESUME);
  EXPECT_EQ(node->pending(), 0u);
  for (std::size_t i = 1; i < cs.size(); ++i) node->handle(cs[i], clock.now);
  traces(trace("r", 0, kN));
  EXPECT_TRUE(committed.sent_.empty());
}

// ---- the commit gate --------------------------------------------------------------------------

TEST_F(MemoryNodeTest, CompleteIterationIsCommittedWithItsChecksum) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto lt0 = make_lt(0);
  iteration("r", lt0);
  const auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.run_id().to_string(), "r");
  EXPECT_EQ(c.iteration(), 0);
  EXPECT_EQ(c.samples(), kN + 1);
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));
  EXPECT_EQ(c.message().to_string(), "committed");
  EXPECT_EQ(store.stored_checksum("r", 0).value_or(0), fjm::checksum(lt0));
  EXPECT_EQ(rows("r", 0), kN / 10 + 1);
  const auto back = store.load_learning("r", 0, 0.001);
  EXPECT_TRUE(same_bits(back.theta, lt0.theta));
  EXPECT_TRUE(same_bits(back.delta, lt0.delta));
  const auto its = store.iterations("r");
  ASSERT_EQ(its.size(), 1u);
  EXPECT_EQ(its[0].figures.J, make_figures(0).J);
  EXPECT_EQ(its[0].wall_time_s, 0.25);
  EXPECT_EQ(node->totals().commits, 1);
  EXPECT_EQ(node->pending(), 0u);
  EXPECT_FALSE(node->next_deadline());
}

TEST_F(MemoryNodeTest, NothingIsCommittedWithoutTheSummaryOrEveryChunk) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto lt0 = make_lt(0);
  auto cs = fp::to_chunks("r", lt0, kChunkTicks);
  ASSERT_EQ(cs.size(), 3u);
  // Chunks (one missing) and the trace, then the summary: nothing yet.
  traces(trace("r", 0, kN));
  node->handle(cs[0], clock.now);
  node->handle(cs[2], clock.now);
  summary("r", make_figures(0));
  node->on_timer(clock.advance(1s));
  EXPECT_TRUE(committed.sent_.empty());
  EXPECT_EQ(store.last_committed("r"), -1);
  node->handle(cs[1], clock.now);  // the last one: committed at once
  EXPECT_TRUE(one_commit().ok());

  // Iteration 1: every chunk, no summary: nothing, even much later.
  const auto lt1 = make_lt(1);
  chunks("r", lt1);
  traces(trace("r", 1, kN));
  node->on_timer(clock.advance(60s));
  EXPECT_TRUE(committed.sent_.empty());
  // (Only the expiry of the buffered iteration, 120 s after its last sample.)
  ASSERT_TRUE(node->next_deadline());
  EXPECT_EQ(*node->next_deadline(), clock.now + 60s);
  summary("r", make_figures(1));
  const auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.iteration(), 1);
  EXPECT_EQ(store.last_committed("r"), 1);
}

TEST_F(MemoryNodeTest, IterationAheadOfTheNextFails) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  iteration("r", make_lt(2));
  const auto c = one_commit();
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.iteration(), 2);
  EXPECT_EQ(c.samples(), 0);
  EXPECT_EQ(c.message().to_string(), "iteration 2 arrives before 1 is committed");
  EXPECT_EQ(store.last_committed("r"), 0);
  EXPECT_EQ(node->totals().failed, 1);
  // The real next one still commits.
  iteration("r", make_lt(1));
  EXPECT_TRUE(one_commit().ok());
}

TEST_F(MemoryNodeTest, ResendOfACommittedIterationIsConfirmedNeverRewritten) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto lt0 = make_lt(0);
  iteration("r", lt0);
  ASSERT_TRUE(one_commit().ok());
  const auto before = store.iterations("r");

  // The same numbers again (a controller restarted after sending them): ok.
  chunks("r", lt0);
  auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));
  EXPECT_EQ(c.samples(), kN + 1);
  EXPECT_EQ(c.message().to_string(), "iteration 0 was already committed (same checksum)");

  // Other numbers: not ok, the stored ones kept.
  auto other = make_lt(0);
  other.delta[5] += 1.0;
  chunks("r", other);
  c = one_commit();
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.checksum(), fjm::checksum(other));
  EXPECT_EQ(c.message().to_string(),
            "iteration 0 was already committed with checksum " + checksum_hex(checksum(lt0)) +
                ", the resend has " + checksum_hex(checksum(other)) + ": kept the stored one");
  EXPECT_EQ(store.stored_checksum("r", 0).value_or(0), fjm::checksum(lt0));
  const auto after = store.iterations("r");
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].committed_utc, before[0].committed_utc);
  EXPECT_EQ(store.counts("r").learning, kN + 1);
  EXPECT_EQ(node->totals().resends, 2);
  EXPECT_EQ(node->totals().commits, 1);
}

// One malformed chunk (or a non-finite summary) used to fail its iteration
// (LearningCommitted ok = false, what was buffered dropped): a controller waiting for that
// commit exits 5. Anyone on the domain can write one: it is rejected and counted, nothing else.
TEST_F(MemoryNodeTest, MalformedChunkOrNonFiniteSummaryIsRejectedAndFailsNothing) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto lt0 = make_lt(0);
  auto cs = fp::to_chunks("r", lt0, kChunkTicks);
  node->handle(cs[0], clock.now);
  auto bad = cs[1];
  bad.total_ticks(kN + 5);
  node->handle(bad, clock.now);
  auto mismatch = cs[1];
  mismatch.count(mismatch.count() - 1);  // count does not match its sequences
  node->handle(mismatch, clock.now);
  auto overflow = cs[1];
  overflow.first_tick(2147483647);  // defect 1: first_tick + count overflowed
  overflow.count(1);
  overflow.theta().resize(kRules);
  overflow.delta().resize(1);
  node->handle(overflow, clock.now);
  auto nan = cs[2];
  nan.theta()[3] = std::numeric_limits<double>::quiet_NaN();
  node->handle(nan, clock.now);
  auto f = make_figures(0);
  f.J = std::numeric_limits<double>::infinity();
  summary("r", f);
  EXPECT_TRUE(committed.sent_.empty());  // nothing failed
  EXPECT_EQ(node->filter().count(Reject::Malformed), 4);
  EXPECT_EQ(node->filter().count(Reject::NonFinite), 1);
  EXPECT_EQ(node->pending(), 1u);  // what was buffered of it is kept
  EXPECT_EQ(node->totals().failed, 0);

  // The real samples: committed, with the chunk buffered before the junk.
  traces(trace("r", 0, kN));
  summary("r", make_figures(0));
  node->handle(cs[1], clock.now);
  node->handle(cs[2], clock.now);
  const auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));
  EXPECT_EQ(store.last_committed("r"), 0);
}

TEST_F(MemoryNodeTest, MalformedChunkOfAFutureIterationAllocatesNothing) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  auto c = fp::to_chunks("r", make_lt(3), kChunkTicks)[0];
  c.delta().resize(5000);  // count 40, 5000 delta values
  node->handle(c, clock.now);
  EXPECT_EQ(node->filter().count(Reject::Malformed), 1);
  EXPECT_EQ(node->pending(), 0u);
  EXPECT_TRUE(committed.sent_.empty());
}

// ---- bounded buffers -----------------------------------------------------

TEST_F(MemoryNodeTest, SamplesBeyondTheWindowAreRejectedNotBuffered) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  // last = -1: iterations 0 .. 0 + window (4) may be buffered.
  for (int k = 0; k < 200; ++k) {
    node->handle(trace_at("r", k, 10), clock.now);
    summary("r", make_figures(k));
    node->handle(fp::to_chunks("r", make_lt(k), kChunkTicks)[0], clock.now);
  }
  EXPECT_EQ(node->pending(), 5u);
  EXPECT_EQ(node->filter().count(Reject::OutOfRange), 3 * 195);
  EXPECT_TRUE(committed.sent_.empty());
  // The window moves with the commits.
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  node->handle(trace_at("r", 5, 10), clock.now);
  EXPECT_EQ(node->pending(), 5u);  // 1..5
  node->handle(trace_at("r", 6, 10), clock.now);
  EXPECT_EQ(node->filter().count(Reject::OutOfRange), 3 * 195 + 1);
  // Chunks of an iteration older than the last committed: not buffered either.
  iteration("r", make_lt(1));
  ASSERT_TRUE(one_commit().ok());
  node->handle(fp::to_chunks("r", make_lt(0), kChunkTicks)[0], clock.now);
  EXPECT_EQ(node->filter().count(Reject::Committed), 1);
}

TEST_F(MemoryNodeTest, WindowIsAnOption) {
  MemoryNode::Options o;
  o.window = 0;
  make_node(o);
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  node->handle(trace_at("r", 0, 10), clock.now);
  node->handle(trace_at("r", 1, 10), clock.now);
  EXPECT_EQ(node->pending(), 1u);
  EXPECT_EQ(node->filter().count(Reject::OutOfRange), 1);
}

TEST_F(MemoryNodeTest, AtMostMaxPendingIterationsTheLeastRecentlyFedIsDropped) {
  MemoryNode::Options o;
  o.max_pending = 3;
  make_node(o);
  const std::string y2 = scenario_text(2.5), h2 = hash_of(y2);
  ASSERT_EQ(resume("a", yaml, hash).status(), RESUME_NEW_RUN);
  ASSERT_EQ(resume("b", y2, h2).status(), RESUME_NEW_RUN);
  node->handle(trace_at("a", 0, 10), clock.advance(1ms));
  node->handle(trace_at("a", 1, 10), clock.advance(1ms));
  node->handle(trace_at("b", 0, 10), clock.advance(1ms));
  node->handle(trace_at("a", 0, 20), clock.advance(1ms));  // a/0 fed again: a/1 is the oldest
  EXPECT_EQ(node->pending(), 3u);
  node->handle(trace_at("b", 1, 10), clock.advance(1ms));  // a new one: a/1 dropped
  EXPECT_EQ(node->pending(), 3u);
  EXPECT_EQ(node->totals().evicted, 1);
  for (int k = 2; k < 5; ++k) node->handle(trace_at("b", k, 10), clock.advance(1ms));
  EXPECT_EQ(node->pending(), 3u);
  EXPECT_EQ(node->totals().evicted, 4);
  // What is left still commits when it completes (b/0 was dropped: a/0 was fed since).
  iteration("a", make_lt(0));
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(store.last_committed("a"), 0);
  const auto lines = node->totals_lines();
  EXPECT_NE(lines[0].find("dropped for newer ones"), std::string::npos) << lines[0];
}

TEST_F(MemoryNodeTest, IterationWithoutASampleForTheExpiryIsDropped) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  traces(trace("r", 0, 50));
  node->handle(fp::to_chunks("r", make_lt(1), kChunkTicks)[0], clock.now);
  EXPECT_EQ(node->pending(), 2u);
  ASSERT_TRUE(node->next_deadline());
  EXPECT_EQ(*node->next_deadline(), clock.now + 120s);
  node->on_timer(clock.advance(60s));
  node->handle(trace_at("r", 0, 60), clock.now);  // progress: iteration 0 lives on
  node->on_timer(clock.advance(60s));  // iteration 1: 120 s without a sample
  EXPECT_EQ(node->pending(), 1u);
  EXPECT_EQ(node->totals().expired, 1);
  EXPECT_EQ(*node->next_deadline(), clock.now + 60s);
  node->on_timer(clock.advance(60s));
  EXPECT_EQ(node->pending(), 0u);
  EXPECT_EQ(node->totals().expired, 2);
  EXPECT_FALSE(node->next_deadline());
  EXPECT_TRUE(committed.sent_.empty());
  EXPECT_NE(node->totals_lines()[0].find("2 buffered iterations expired"), std::string::npos);
  // Sent again in full: committed.
  iteration("r", make_lt(0));
  EXPECT_TRUE(one_commit().ok());
}

TEST_F(MemoryNodeTest, PendingExpiryIsAnOption) {
  MemoryNode::Options o;
  o.pending_expiry = 5s;
  make_node(o);
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  node->handle(trace_at("r", 0, 10), clock.now);
  EXPECT_EQ(*node->next_deadline(), clock.now + 5s);
  node->on_timer(clock.advance(5s));
  EXPECT_EQ(node->pending(), 0u);
}

TEST_F(MemoryNodeTest, UnknownRunIdsAreRememberedUpToTheCap) {
  MemoryNode::Options o;
  o.max_unknown = 8;
  make_node(o);
  for (int i = 0; i < 1000; ++i) node->handle(trace_at("x" + std::to_string(i), 0, 10), clock.now);
  EXPECT_EQ(node->filter().count(Reject::UnknownRun), 1000);
  EXPECT_EQ(node->pending(), 0u);
  // A run created after it was looked up as unknown is known at once.
  ASSERT_EQ(resume("x999", yaml, hash).status(), RESUME_NEW_RUN);
  node->handle(trace_at("x999", 0, 10), clock.now);
  EXPECT_EQ(node->pending(), 1u);
}

TEST_F(MemoryNodeTest, AnswersAreRememberedForAtMostMaxAnsweredRuns) {
  MemoryNode::Options o;
  o.max_answered = 2;
  make_node(o);
  ASSERT_EQ(resume("a", yaml, hash, 7).status(), RESUME_NEW_RUN);
  EXPECT_EQ(resume("a", yaml, hash, 7).status(), RESUME_NEW_RUN);  // remembered: the same answer
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(resume("junk" + std::to_string(i), yaml, "0000000000000000", 8).status(),
              RESUME_REFUSED);
  // 'a' was forgotten: the repeat is handled as a request of its own (the run exists: RESUME).
  EXPECT_EQ(resume("a", yaml, hash, 7).status(), RESUME_RESUME);
  EXPECT_EQ(store.runs().size(), 1u);
}

TEST_F(MemoryNodeTest, HeldRepliesAreCapped) {
  MemoryNode::Options o;
  o.max_held = 4;
  make_node(o);
  reply.matched_ = 0;  // no reader: replies are held
  for (int i = 0; i < 6; ++i) node->handle(request("h" + std::to_string(i), yaml, hash), clock.now);
  EXPECT_EQ(reply.sent_.size(), 5u);  // the fifth held one sent them all; the sixth is held
  EXPECT_TRUE(node->holding_replies());
}

TEST_F(MemoryNodeTest, TraceGraceWaitsForTheTailAndCommitsAtTheDeadline) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  // Iteration 0: complete, the trace without its final tick: waits.
  traces(trace("r", 0, 50));
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  EXPECT_TRUE(committed.sent_.empty());
  EXPECT_EQ(node->waiting(), 1u);
  ASSERT_TRUE(node->next_deadline());
  EXPECT_EQ(*node->next_deadline(), clock.now + 200ms);
  node->on_timer(clock.advance(150ms));
  EXPECT_TRUE(committed.sent_.empty());
  // The tail arrives in time: committed at once, with it.
  traces({trace_at("r", 0, 60), trace_at("r", 0, kN)});
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(rows("r", 0), 8);  // 0..50 (6), 60, 100
  EXPECT_FALSE(node->next_deadline());

  // Iteration 1: the tail never comes; a late trace sample moves the deadline.
  summary("r", make_figures(1));
  chunks("r", make_lt(1));
  EXPECT_EQ(*node->next_deadline(), clock.now + 200ms);
  node->on_timer(clock.advance(100ms));
  traces({trace_at("r", 1, 0)});
  EXPECT_EQ(*node->next_deadline(), clock.now + 200ms);
  node->on_timer(clock.advance(199ms));
  EXPECT_TRUE(committed.sent_.empty());
  node->on_timer(clock.advance(1ms));
  const auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.iteration(), 1);
  EXPECT_EQ(rows("r", 1), 1);
  EXPECT_EQ(node->waiting(), 0u);

  // Iteration 2: with its whole trace: committed at once, no waiting.
  iteration("r", make_lt(2));
  EXPECT_TRUE(one_commit().ok());

  // Iteration 3 aborted at tick 40: its trace ends there, which completes it.
  auto f = make_figures(3);
  f.abort_tick = 40;
  f.violated = true;
  traces(trace("r", 3, 40));
  node->handle(fp::to_summary("r", f, kN + 1, 0.1), clock.now);
  chunks("r", make_lt(3));
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(store.iterations("r").back().figures.abort_tick, 40);
}

TEST_F(MemoryNodeTest, NoTraceGraceCommitsAtOnce) {
  MemoryNode::Options o;
  o.trace_grace = 0ms;
  make_node(o);
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(rows("r", 0), 0);
}

TEST_F(MemoryNodeTest, FinishCommitsWhatIsWaitingForItsTrace) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  traces(trace("r", 0, 30));
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  EXPECT_TRUE(committed.sent_.empty());
  node->finish(clock.advance(1ms));
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(rows("r", 0), 4);
  EXPECT_EQ(node->waiting(), 0u);
}

// Found by the soak: a memory restarted in the middle of a trial received only the trace
// written after it matched and committed the iteration with 266 of 501 trace rows. A trace
// without its first rows is not committed (not even at finish); the controller's resend (trace
// from tick 0 first, then the summary and chunks) is stored whole.
TEST_F(MemoryNodeTest, TraceWithoutItsFirstRowsWaitsForTheResend) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto full = trace("r", 0, kN);
  traces(std::vector<TrackingError>(full.begin() + full.size() / 2, full.end()));
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  node->on_timer(clock.advance(10s));
  EXPECT_TRUE(committed.sent_.empty());
  // The resend: the whole trace, then the summary and the learning samples again.
  // (Committed once the resent trace is whole; the resent summary and chunks after it are
  // confirmed as a resend of a committed iteration.)
  traces(full);
  ASSERT_EQ(committed.sent_.size(), 1u);
  EXPECT_TRUE(committed.sent_[0].ok());
  EXPECT_EQ(rows("r", 0), int(full.size()));
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  ASSERT_EQ(committed.sent_.size(), 2u);
  EXPECT_TRUE(committed.sent_[1].ok());
  EXPECT_EQ(rows("r", 0), int(full.size()));
}

TEST_F(MemoryNodeTest, TraceWithoutItsFirstRowsIsNotCommittedAtFinish) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  const auto full = trace("r", 0, kN);
  traces(std::vector<TrackingError>(full.begin() + 1, full.end()));
  summary("r", make_figures(0));
  chunks("r", make_lt(0));
  node->finish(clock.advance(1ms));
  EXPECT_TRUE(committed.sent_.empty());
}

TEST_F(MemoryNodeTest, RestartedTraceIsDropped) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  // The first attempt's trace (every 20 ticks up to 60), then the iteration restarted.
  traces(trace("r", 0, 60, 20));
  iteration("r", make_lt(0));  // every 10 ticks, 0..100
  EXPECT_TRUE(one_commit().ok());
  const auto stored = store.load_traces("r", 0);
  ASSERT_EQ(stored.size(), std::size_t(kN / 10 + 1));
  for (std::size_t i = 0; i < stored.size(); ++i) EXPECT_EQ(stored[i].tick, int(i) * 10);
}

// ---- deferred replies -------------------------------------------------------------------------

TEST_F(MemoryNodeTest, ReplyIsHeldUntilItsReaderMatches) {
  reply.matched_ = 0;
  const auto t0 = clock.now;
  node->handle(request("r", yaml, hash, 5), clock.now);
  EXPECT_TRUE(reply.sent_.empty());
  EXPECT_TRUE(node->holding_replies());
  ASSERT_TRUE(node->next_deadline());
  EXPECT_EQ(*node->next_deadline(), t0 + 10s);
  EXPECT_TRUE(store.find_run("r"));  // the request was acted on; only the answer waits
  node->on_timer(clock.advance(3s));
  EXPECT_TRUE(reply.sent_.empty());
  reply.matched_ = 1;
  node->on_timer(clock.advance(10ms));
  auto sent = reply.take();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].status(), RESUME_NEW_RUN);
  EXPECT_EQ(sent[0].request_id(), 5u);
  EXPECT_FALSE(node->holding_replies());
  EXPECT_FALSE(node->next_deadline());
}

TEST_F(MemoryNodeTest, RepeatedRequestWhileItsReplyIsHeldIsNotQueuedTwice) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  reply.matched_ = 0;
  node->handle(request("r", yaml, hash, 77), clock.now);
  node->on_timer(clock.advance(1s));
  node->handle(request("r", yaml, hash, 77), clock.now);  // repeated every second
  node->on_timer(clock.advance(1s));
  node->handle(request("r", yaml, hash, 77), clock.now);
  EXPECT_TRUE(reply.sent_.empty());
  reply.matched_ = 1;
  node->on_timer(clock.advance(1ms));
  const auto sent = reply.take();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].status(), RESUME_RESUME);
  EXPECT_EQ(restore.take().size(), 1u);
  EXPECT_EQ(node->totals().requests, 4);
  // Once sent, a repeat is answered again (its reply may have been lost).
  node->handle(request("r", yaml, hash, 77), clock.now);
  EXPECT_EQ(reply.take().size(), 1u);
  EXPECT_EQ(restore.take().size(), 1u);
}

TEST_F(MemoryNodeTest, ReplyIsSentAnywayAfterTenSeconds) {
  reply.matched_ = 0;
  node->handle(request("r", yaml, hash, 5), clock.now);
  node->handle(request("", yaml, hash, 6), clock.now);  // a second one, held behind the first
  node->on_timer(clock.advance(9999ms));
  EXPECT_TRUE(reply.sent_.empty());
  node->on_timer(clock.advance(1ms));
  auto sent = reply.take();
  ASSERT_EQ(sent.size(), 2u);  // in request order
  EXPECT_EQ(sent[0].request_id(), 5u);
  EXPECT_EQ(sent[1].request_id(), 6u);
  EXPECT_EQ(sent[1].status(), RESUME_REFUSED);
  EXPECT_FALSE(node->holding_replies());
}

TEST_F(MemoryNodeTest, RestoreChunksAreHeldUntilTheirReaderMatches) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  restore.matched_ = 0;
  node->handle(request("r", yaml, hash, 8), clock.now);
  auto sent = reply.take();
  ASSERT_EQ(sent.size(), 1u);  // the reply's reader is there
  EXPECT_EQ(sent[0].status(), RESUME_RESUME);
  EXPECT_TRUE(restore.sent_.empty());
  EXPECT_EQ(*node->next_deadline(), clock.now + 10s);
  node->on_timer(clock.advance(2s));
  EXPECT_TRUE(restore.sent_.empty());
  restore.matched_ = 1;
  node->on_timer(clock.advance(1ms));
  EXPECT_EQ(restore.take().size(), 1u);

  // Never matched: published after 10 s from the reply.
  restore.matched_ = 0;
  node->handle(request("r", yaml, hash, 9), clock.now);
  ASSERT_EQ(reply.take().size(), 1u);
  node->on_timer(clock.advance(9s));
  EXPECT_TRUE(restore.sent_.empty());
  node->on_timer(clock.advance(1s));
  EXPECT_EQ(restore.take().size(), 1u);
  EXPECT_FALSE(node->holding_replies());
}

TEST_F(MemoryNodeTest, FinishSendsHeldRepliesWithoutWaiting) {
  reply.matched_ = 0;
  node->handle(request("r", yaml, hash, 5), clock.now);
  EXPECT_TRUE(reply.sent_.empty());
  node->finish(clock.advance(1ms));
  EXPECT_EQ(reply.take().size(), 1u);
  EXPECT_FALSE(node->holding_replies());
}

TEST_F(MemoryNodeTest, MatchWaitIsAnOption) {
  MemoryNode::Options o;
  o.match_wait = 500ms;
  make_node(o);
  reply.matched_ = 0;
  node->handle(request("r", yaml, hash, 5), clock.now);
  EXPECT_EQ(*node->next_deadline(), clock.now + 500ms);
  node->on_timer(clock.advance(500ms));
  EXPECT_EQ(reply.take().size(), 1u);
}

// ---- the sample filter and the counters -------------------------------------------------------

TEST_F(MemoryNodeTest, EveryIgnoredSampleIsCountedByReason) {
  // Samples of a run the memory does not know: ignored, no answer.
  iteration("stranger", make_lt(0));
  EXPECT_TRUE(committed.sent_.empty());
  EXPECT_EQ(node->filter().count(Reject::UnknownRun), 1 + 3 + kN / 10 + 1);
  EXPECT_FALSE(store.find_run("stranger"));

  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  // Negative iterations; tracking errors out of range or with a non-finite time.
  summary("r", make_figures(-1));
  auto neg = fp::to_chunks("r", make_lt(-1), kChunkTicks);
  node->handle(neg[0], clock.now);
  node->handle(trace_at("r", 0, kN + 1), clock.now);
  node->handle(trace_at("r", 0, -1), clock.now);
  auto bad_t = trace_at("r", 0, 3);
  bad_t.t(std::numeric_limits<double>::quiet_NaN());
  node->handle(bad_t, clock.now);
  EXPECT_EQ(node->filter().count(Reject::OutOfRange), 4);
  EXPECT_EQ(node->filter().count(Reject::NonFinite), 1);
  EXPECT_TRUE(committed.sent_.empty());

  // A duplicate chunk: ignored, the iteration still commits once.
  const auto lt0 = make_lt(0);
  const auto cs = fp::to_chunks("r", lt0, kChunkTicks);
  node->handle(cs[0], clock.now);
  node->handle(cs[0], clock.now);
  EXPECT_EQ(node->filter().count(Reject::Duplicate), 1);
  iteration("r", lt0);  // cs[0] again: a second duplicate
  EXPECT_EQ(node->filter().count(Reject::Duplicate), 2);
  const auto c = one_commit();
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));

  // The summary and the trace of a committed iteration (a restarted memory's transient-local
  // history): ignored.
  summary("r", make_figures(0));
  node->handle(trace_at("r", 0, 10), clock.now);
  EXPECT_EQ(node->filter().count(Reject::Committed), 2);
  EXPECT_TRUE(committed.sent_.empty());
  EXPECT_EQ(node->pending(), 0u);

  EXPECT_EQ(node->filter().total(), (1 + 3 + kN / 10 + 1) + 4 + 1 + 2 + 2);
  const auto lines = node->totals_lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "totals: 1 iterations committed, 0 resends confirmed, 1 resume requests");
  EXPECT_EQ(lines[1], "totals: ignored samples: " + node->filter().summary());
  EXPECT_NE(lines[1].find("15 of unknown runs"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("4 out of range"), std::string::npos) << lines[1];
}

TEST_F(MemoryNodeTest, TotalsWhenNothingWasIgnored) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  const auto lines = node->totals_lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "totals: 1 iterations committed, 0 resends confirmed, 1 resume requests");
  EXPECT_EQ(lines[1], "totals: no sample ignored or rejected");
}

TEST_F(MemoryNodeTest, AStartedNodeKnowsTheStoredRuns) {
  // A (re)started memory: the run and its last committed iteration come from the file.
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  iteration("r", make_lt(0));
  ASSERT_TRUE(one_commit().ok());
  make_node();
  summary("r", make_figures(0));  // committed before the restart
  EXPECT_EQ(node->filter().count(Reject::Committed), 1);
  iteration("r", make_lt(1));
  EXPECT_TRUE(one_commit().ok());
  EXPECT_EQ(store.last_committed("r"), 1);
}

TEST_F(MemoryNodeTest, FailedPublishIsLoggedNotFatal) {
  ASSERT_EQ(resume("r", yaml, hash).status(), RESUME_NEW_RUN);
  committed.fail_ = true;
  iteration("r", make_lt(0));
  EXPECT_EQ(store.last_committed("r"), 0);  // committed; only the confirmation was lost
  committed.fail_ = false;
  chunks("r", make_lt(0));  // the controller's resend: confirmed
  EXPECT_TRUE(one_commit().ok());
}

// --- the learned model state (controller.model_adaptation) ------------------------------

TEST_F(MemoryNodeTest, ModelStateIsCommittedWithTheIterationAndRestoredOnResume) {
  ASSERT_EQ(resume("m", yaml, hash).status(), RESUME_NEW_RUN);
  LearningTrajectory lt0 = make_lt(0);
  lt0.model = {18.5, 43.25, 1e-3, -0.0, 2.5e-4};
  iteration("m", lt0);
  const auto c = one_commit();
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));  // the model state is in the commit gate's checksum
  LearningTrajectory without = lt0;
  without.model.clear();
  EXPECT_NE(c.checksum(), fjm::checksum(without));
  EXPECT_TRUE(same_bits(store.load_learning("m", 0, 0.001).model, lt0.model));
  const auto r = resume("m", yaml, hash);
  ASSERT_EQ(r.status(), RESUME_RESUME);
  fp::ChunkAssembler back("m", 0, kN);
  for (const auto& ch : restore.take()) {
    EXPECT_EQ(ch.model(), lt0.model);  // every restore chunk carries it
    EXPECT_EQ(back.add(ch), fp::ChunkAssembler::Added::Ok);
  }
  ASSERT_TRUE(back.complete());
  EXPECT_TRUE(same_bits(back.trajectory().model, lt0.model));
  EXPECT_EQ(fjm::checksum(back.trajectory()), fjm::checksum(lt0));
}

TEST_F(MemoryNodeTest, ChunksWithDifferentModelStatesAreNotCommitted) {
  ASSERT_EQ(resume("m", yaml, hash).status(), RESUME_NEW_RUN);
  LearningTrajectory lt0 = make_lt(0);
  lt0.model = {18.5, 43.25, 1e-3, 0.0, 2.5e-4};
  auto cs = fp::to_chunks("m", lt0, kChunkTicks);
  ASSERT_GE(cs.size(), 2u);
  cs[1].model()[0] = 18.75;  // one chunk disagrees: refused, nothing committed
  traces(trace("m", 0, kN));
  summary("m", make_figures(0));
  for (const auto& ch : cs) node->handle(ch, clock.now);
  EXPECT_TRUE(committed.take().empty());
  EXPECT_FALSE(store.stored_checksum("m", 0));
  // A model state of the wrong size is refused by check_chunk.
  LearningChunk bad = cs[0];
  bad.model({1.0, 2.0});
  EXPECT_NE(fp::check_chunk(bad, kN + 1).find("model state has 2 values"), std::string::npos);
}

}  // namespace
}  // namespace fjm::nodes

// ---- the wiring's worker (fjm-memory: DDS listeners push, one thread feeds the node) ----------
namespace fjm::app {
namespace {

// What the worker's handlers saw, in order ("e1", "t", "f", ...), with a wait for a count.
struct Journal {
  void add(std::string s) {
    std::lock_guard<std::mutex> lock(m);
    seen.push_back(std::move(s));
    cv.notify_all();
  }
  bool wait_for(std::function<bool(const std::vector<std::string>&)> pred,
                std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, timeout, [&] { return pred(seen); });
  }
  std::vector<std::string> get() {
    std::lock_guard<std::mutex> lock(m);
    return seen;
  }
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::string> seen;
};

std::size_t count_of(const std::vector<std::string>& v, const std::string& s) {
  return std::size_t(std::count(v.begin(), v.end(), s));
}

TEST(SerialWorker, HandlesEventsInOrderThenFinishesOnce) {
  Journal j;
  std::thread::id worker_thread;
  SerialWorker<int> w({[&](int& e, auto) {
                         worker_thread = std::this_thread::get_id();
                         if (e == 3) throw std::runtime_error("bad event");  // logged, goes on
                         j.add("e" + std::to_string(e));
                       },
                       [&](auto) { j.add("t"); }, {}, [&](auto) { j.add("f"); }, {}});
  for (int i = 1; i <= 5; ++i) w.push(i);  // queued before the thread starts
  w.start();
  w.stop();
  w.push(6);  // after stop: ignored
  w.stop();   // idempotent
  const auto seen = j.get();
  std::vector<std::string> events;
  for (const auto& s : seen)
    if (s[0] == 'e') events.push_back(s);
  EXPECT_EQ(events, (std::vector<std::string>{"e1", "e2", "e4", "e5"}));
  EXPECT_EQ(count_of(seen, "f"), 1u);
  EXPECT_EQ(seen.back(), "f");
  EXPECT_GE(count_of(seen, "t"), 5u);  // after every event (the throwing one included)
  EXPECT_NE(worker_thread, std::this_thread::get_id());
  EXPECT_EQ(w.queued(), 0u);
}

// The queue is bounded in events and in bytes: beyond either an event is dropped, counted and
// logged once; what was queued is still handled in order, and room frees up as it is handled.
TEST(SerialWorker, FullQueueDropsCountsAndLogsOnce) {
  fjm::testing::LogCapture log;
  Journal j;
  using W = SerialWorker<int>;
  W::Handlers h{[&](int& e, auto) { j.add("e" + std::to_string(e)); }, {}, {}, {},
                [](const int& e) { return std::size_t(e >= 100 ? 1000 : 10); }};
  W w(h, W::Limits{3, 1015});
  EXPECT_TRUE(w.push(1));
  EXPECT_TRUE(w.push(2));
  EXPECT_FALSE(w.push(100));  // 10 + 10 + 1000 > 1015 bytes
  EXPECT_TRUE(w.push(3));
  EXPECT_FALSE(w.push(4));    // 3 events at most
  EXPECT_FALSE(w.push(5));
  EXPECT_EQ(w.dropped(), 3u);
  EXPECT_EQ(w.queued(), 3u);
  w.start();
  ASSERT_TRUE(j.wait_for([](const auto& v) { return v.size() == 3; }));
  EXPECT_TRUE(w.push(101));  // room again: 1000 bytes alone fit
  w.stop();
  EXPECT_EQ(j.get(), (std::vector<std::string>{"e1", "e2", "e3", "e101"}));
  EXPECT_EQ(w.dropped(), 3u);
  EXPECT_EQ(log.count("queue is full"), 1);  // logged once, not per dropped event
}

TEST(SerialWorker, TimerRunsAtTheDeadlineAndOnWake) {
  Journal j;
  std::atomic<bool> armed{true};
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<long long> timer_after_ms{-1};
  SerialWorker<int> w({[&](int&, auto) {},
                       [&](auto now) {
                         if (armed && now >= t0 + std::chrono::milliseconds(50)) {
                           armed = false;
                           timer_after_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                                now - t0)
                                                .count();
                           j.add("deadline");
                         } else {
                           j.add("t");
                         }
                       },
                       [&]() -> std::optional<std::chrono::steady_clock::time_point> {
                         if (armed) return t0 + std::chrono::milliseconds(50);
                         return std::nullopt;
                       },
                       {}, {}});
  w.start();
  // No event at all: the timer runs at the deadline.
  ASSERT_TRUE(j.wait_for([](const auto& v) { return count_of(v, "deadline") == 1; }));
  EXPECT_GE(timer_after_ms.load(), 50);
  // No deadline any more: only a wake() runs the timer.
  const auto before = count_of(j.get(), "t");
  w.wake();
  EXPECT_TRUE(j.wait_for([&](const auto& v) { return count_of(v, "t") > before; }));
  w.stop();
}

}  // namespace

}  // namespace fjm::app
