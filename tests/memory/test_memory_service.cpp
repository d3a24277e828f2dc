// fjm-memory over DDS: the built binary runs as a child process on its own domain and temp
// database; the test plays the controller with transport::Writer / Reader.
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <SQLiteCpp/SQLiteCpp.h>
#include <gtest/gtest.h>

#include "learning_samples.hpp"
#include "scenario_text.hpp"
#include "temp_dir.hpp"
#include "test_domain.hpp"

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include "fjm/protocol/protocol.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm/store/store.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"

namespace {

namespace fs = std::filesystem;
namespace ft = fjm::transport;
namespace fp = fjm::protocol;
using namespace std::chrono_literals;

// Domains 20..59, one per running test process (tests/common/test_domain.hpp): clear of the real
// runs' default 0, of the monitor test (60..99), the transport tests (100..189) and the
// fixed-domain script tests (FJM_TEST_DOMAIN_BASE, 190 on).
int test_domain() { return fjm::testing::claim_test_domain(20, 40); }

// Generous: a loaded CI machine can take many seconds for discovery.
constexpr auto kWait = std::chrono::seconds(30);

constexpr int kN = 1000;  // ticks 0..1000 (T = 1 s, dt = 1 ms)

std::string scenario_text(double c1,
                          const char* timing = "{T: 1.0, dt: 0.001, Ts: 0.9, iterations: 5}") {
  return fjm::testing::m1_scenario_text("memory-test", c1, timing);
}
using fjm::testing::hash_of;

fjm::LearningTrajectory make_lt(int k, int n = kN) { return fjm::testing::learning_samples(k, n); }
fjm::IterationFigures make_figures(int k) { return fjm::testing::iteration_figures(k); }

template <class T>
class Inbox {
 public:
  void push(const T& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(s);
    cv_.notify_all();
  }
  // Waits for a sample (arrived after `from` earlier ones) satisfying pred.
  bool wait(std::function<bool(const T&)> pred, T* out, std::chrono::milliseconds timeout,
            std::size_t from = 0) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] {
      for (std::size_t i = from; i < samples_.size(); ++i) {
        if (pred(samples_[i])) {
          if (out) *out = samples_[i];
          return true;
        }
      }
      return false;
    });
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }
  std::vector<T> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> samples_;
};

using TempDir = fjm::testing::TempDir;

// The fjm-memory child process; killed (SIGKILL) and reaped whenever the guard goes, also when
// a test fails or throws. Its stderr goes to a log file, printed when the test failed.
class MemoryProcess {
 public:
  MemoryProcess(std::string db, std::string log) : db_(std::move(db)), log_(std::move(log)) {}
  ~MemoryProcess() {
    kill_now();
    if (::testing::Test::HasFailure()) {
      std::ifstream in(log_);
      std::cerr << "---- fjm-memory log (" << log_ << ") ----\n" << in.rdbuf() << "----\n";
    }
  }
  MemoryProcess(const MemoryProcess&) = delete;
  MemoryProcess& operator=(const MemoryProcess&) = delete;

  void start(const std::string& log_level = "debug") {
    ASSERT_LT(pid_, 0) << "already running";
    const std::string domain = std::to_string(test_domain());
    // FJM_TEST_MEMORY_EXE / FJM_TEST_PROFILE: another binary or profile (e.g. an older build,
    // to measure a regression by hand).
    const char* exe_env = std::getenv("FJM_TEST_MEMORY_EXE");
    const char* profile_env = std::getenv("FJM_TEST_PROFILE");
    const std::string exe = exe_env && *exe_env ? exe_env : FJM_MEMORY_EXE;
    const std::string profile = profile_env && *profile_env ? profile_env : FJM_PROFILE_FILE;
    std::vector<std::string> args = {exe,       "--db",    db_,         "--domain",  domain,
                                      "--profile", profile, "--log-level", log_level};
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, 2);
        dup2(fd, 1);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(args[0].c_str(), argv.data());
      _exit(127);
    }
  }
  // Sends `sig` and waits up to `timeout` for the exit; returns the wait status (-1: timeout,
  // then SIGKILLed).
  int stop(int sig, std::chrono::milliseconds timeout = 30s) {
    if (pid_ < 0) return -1;
    ::kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return status;
      }
      std::this_thread::sleep_for(20ms);
    }
    kill_now();
    return -1;
  }
  void kill_now() {
    if (pid_ < 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  pid_t pid() const { return pid_; }
  std::string log_text() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string db_, log_;
  pid_t pid_ = -1;
};

// The controller side of the protocol.
class Controller {
 public:
  Controller()
      : participant_(test_domain(), FJM_PROFILE_FILE),
        request_(participant_, fjm::TOPIC_RESUME_REQUEST,
                 ft::qos_for_topic(fjm::TOPIC_RESUME_REQUEST)),
        summary_(participant_, fjm::TOPIC_ITERATION_SUMMARY,
                 ft::qos_for_topic(fjm::TOPIC_ITERATION_SUMMARY)),
        chunk_(participant_, fjm::TOPIC_LEARNING_CHUNK,
               ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK)),
        tracking_(participant_, fjm::TOPIC_TRACKING_ERROR,
                  ft::qos_for_topic(fjm::TOPIC_TRACKING_ERROR)),
        reply_(participant_, fjm::TOPIC_RESUME_REPLY, ft::qos_for_topic(fjm::TOPIC_RESUME_REPLY),
               [this](const fjm::ResumeReply& r) { replies.push(r); }),
        restore_(participant_, fjm::TOPIC_LEARNING_RESTORE,
                 ft::qos_for_topic(fjm::TOPIC_LEARNING_RESTORE),
                 [this](const fjm::LearningChunk& c) { restores.push(c); }),
        committed_(participant_, fjm::TOPIC_LEARNING_COMMITTED,
                   ft::qos_for_topic(fjm::TOPIC_LEARNING_COMMITTED),
                   [this](const fjm::LearningCommitted& c) { commits.push(c); }) {}

  // All seven endpoints matched with the memory's, within one overall deadline.
  bool wait_for_memory(std::chrono::milliseconds timeout = 60s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto left = [&] {
      return std::max(std::chrono::milliseconds(1),
                      std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now()));
    };
    return request_.wait_for_matched(left()) && summary_.wait_for_matched(left()) &&
           chunk_.wait_for_matched(left()) && tracking_.wait_for_matched(left()) &&
           reply_.wait_for_matched(left()) && restore_.wait_for_matched(left()) &&
           committed_.wait_for_matched(left());
  }

  fjm::ResumeReply resume(const std::string& run, const std::string& yaml,
                          const std::string& hash, bool new_run = false) {
    fjm::ResumeRequest req;
    req.run_id(run);
    req.scenario_hash(hash);
    req.new_run(new_run);
    req.request_id(++request_id_ + (std::uint64_t(getpid()) << 32));
    req.scenario_yaml(yaml);
    const std::size_t from = replies.size();
    EXPECT_TRUE(request_.write(req));
    fjm::ResumeReply reply;
    const auto id = req.request_id();
    const bool got = replies.wait([&](const fjm::ResumeReply& r) { return r.request_id() == id; },
                                  &reply, kWait, from);
    EXPECT_TRUE(got) << "no resume reply for run " << run;
    return reply;
  }

  bool write_chunk(const fjm::LearningChunk& c) { return chunk_.write(c); }
  bool write_tracking(const fjm::TrackingError& e) { return tracking_.write(e); }
  bool write_summary(const fjm::IterationSummary& s) { return summary_.write(s); }

  void send_trace(const std::string& run, int k, int first, int last, int every) {
    for (int i = first; every > 0 && i <= last; i += every) {
      fjm::TrackingSample s;
      s.tick = i;
      s.t = i * 0.001;
      s.y_d = std::sin(s.t);
      s.x1 = s.y_d + k;
      s.lower = s.y_d - 0.07;
      s.upper = s.y_d + 0.07;
      s.u = s.u_sat = 1.0;
      if (i == last_tick_) s.u = s.u_sat = std::numeric_limits<double>::quiet_NaN();
      EXPECT_TRUE(tracking_.write(fp::to_tracking_error(run, k, s)));
    }
  }

  // trace_every <= 0: no tracking error at all.
  void send_iteration(const std::string& run, const fjm::LearningTrajectory& lt,
                      bool summary_first = true, int trace_every = 50) {
    send_iteration(run, lt, fp::to_summary(run, make_figures(lt.iteration), kN + 1, 0.5),
                   summary_first, trace_every);
  }
  void send_iteration(const std::string& run, const fjm::LearningTrajectory& lt,
                      const fjm::IterationSummary& summary, bool summary_first, int trace_every) {
    send_trace(run, lt.iteration, 0, kN, trace_every);
    if (summary_first) {
      EXPECT_TRUE(summary_.write(summary));
    }
    for (const auto& c : fp::to_chunks(run, lt)) EXPECT_TRUE(chunk_.write(c));
    if (!summary_first) {
      EXPECT_TRUE(summary_.write(summary));
    }
  }

  // The next learning_committed of (run, k) after `from` earlier ones.
  bool wait_committed(const std::string& run, int k, fjm::LearningCommitted* out,
                      std::size_t from, std::chrono::milliseconds timeout = kWait) {
    return commits.wait(
        [&](const fjm::LearningCommitted& c) {
          return fp::str(c.run_id()) == run && c.iteration() == k;
        },
        out, timeout, from);
  }

  Inbox<fjm::ResumeReply> replies;
  Inbox<fjm::LearningChunk> restores;
  Inbox<fjm::LearningCommitted> commits;

 private:
  ft::Participant participant_;
  ft::Writer<fjm::ResumeRequest, fjm::ResumeRequestPubSubType> request_;
  ft::Writer<fjm::IterationSummary, fjm::IterationSummaryPubSubType> summary_;
  ft::Writer<fjm::LearningChunk, fjm::LearningChunkPubSubType> chunk_;
  ft::Writer<fjm::TrackingError, fjm::TrackingErrorPubSubType> tracking_;
  ft::Reader<fjm::ResumeReply, fjm::ResumeReplyPubSubType> reply_;
  ft::Reader<fjm::LearningChunk, fjm::LearningChunkPubSubType> restore_;
  ft::Reader<fjm::LearningCommitted, fjm::LearningCommittedPubSubType> committed_;
  std::uint64_t request_id_ = 0;

 public:
  int last_tick_ = kN;  // the trace's last tick (n of the run)
};

// VmRSS and VmHWM (peak) of a process [kB] (/proc/PID/status); -1 if unreadable.
std::pair<long, long> rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  long rss = -1, hwm = -1;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stol(line.substr(6));
    if (line.rfind("VmHWM:", 0) == 0) hwm = std::stol(line.substr(6));
  }
  return {rss, hwm};
}

long long count(const std::string& db, const std::string& sql) {
  SQLite::Database d(db, SQLite::OPEN_READONLY);
  return d.execAndGet(sql).getInt64();
}

// Reassembles the restore chunks of (run, k) received after `from` earlier ones.
bool restored(Controller& c, const std::string& run, int k, fjm::LearningTrajectory* out,
              std::size_t from, int n = kN) {
  fp::ChunkAssembler as(run, k, n);
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  std::size_t seen = from;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto all = c.restores.all();
    for (; seen < all.size(); ++seen) as.add(all[seen]);
    if (as.complete()) {
      *out = as.take();
      return true;
    }
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

class MemoryService : public ::testing::Test {
 protected:
  TempDir dir;
  std::string db = dir.file("memory.db");
  MemoryProcess memory{db, dir.file("memory.log")};
  const std::string yaml = scenario_text(2.0);
  const std::string hash = hash_of(yaml);
};

}  // namespace

TEST_F(MemoryService, NewRunCommitResendResumeRefuse) {
  memory.start();
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory()) << "fjm-memory did not appear on domain " << test_domain();

  // New run.
  auto reply = ctl.resume("run-a", yaml, hash);
  EXPECT_EQ(reply.status(), fjm::RESUME_NEW_RUN) << reply.message().to_string();
  EXPECT_EQ(reply.next_iteration(), 0);
  EXPECT_EQ(reply.last_iteration(), -1);
  EXPECT_EQ(reply.n_ticks(), kN);

  // Iteration 0: committed with the right checksum.
  const auto lt0 = make_lt(0);
  ctl.send_iteration("run-a", lt0);
  fjm::LearningCommitted c;
  ASSERT_TRUE(ctl.wait_committed("run-a", 0, &c, 0));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));
  EXPECT_EQ(c.samples(), kN + 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM learning WHERE run_id='run-a'"), kN + 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM traces WHERE run_id='run-a'"), kN / 50 + 1);

  // The same iteration again (a controller restarted after sending it): confirmed, not rewritten.
  std::size_t from = ctl.commits.size();
  ctl.send_iteration("run-a", lt0);
  ASSERT_TRUE(ctl.wait_committed("run-a", 0, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(c.checksum(), fjm::checksum(lt0));
  EXPECT_EQ(count(db, "SELECT count(*) FROM learning WHERE run_id='run-a'"), kN + 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM iterations WHERE run_id='run-a'"), 1);

  // A resend with other numbers: not ok, the stored one is kept.
  from = ctl.commits.size();
  auto other = make_lt(0);
  other.delta[5] += 1.0;
  ctl.send_iteration("run-a", other);
  ASSERT_TRUE(ctl.wait_committed("run-a", 0, &c, from));
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().to_string().find("already committed"), std::string::npos);

  // Resume with the same scenario: next iteration 1, and the stored trajectory comes back.
  from = ctl.restores.size();
  reply = ctl.resume("run-a", yaml, hash);
  EXPECT_EQ(reply.status(), fjm::RESUME_RESUME) << reply.message().to_string();
  EXPECT_EQ(reply.next_iteration(), 1);
  EXPECT_EQ(reply.last_iteration(), 0);
  EXPECT_EQ(reply.n_ticks(), kN);
  fjm::LearningTrajectory back;
  ASSERT_TRUE(restored(ctl, "run-a", 0, &back, from));
  EXPECT_TRUE(same_bits(back.theta, lt0.theta));
  EXPECT_TRUE(same_bits(back.delta, lt0.delta));
  EXPECT_EQ(fjm::checksum(back), fjm::checksum(lt0));

  // Another scenario under the same run id: refused with the reason.
  const std::string yaml2 = scenario_text(3.0);
  const std::string hash2 = hash_of(yaml2);
  ASSERT_NE(hash2, hash);
  reply = ctl.resume("run-a", yaml2, hash2);
  EXPECT_EQ(reply.status(), fjm::RESUME_REFUSED);
  EXPECT_EQ(reply.message().to_string(), "run 'run-a' was stored with scenario " + hash +
                                             " (memory-test), not " + hash2 +
                                             "; use --new-run or another --run-id");

  // A new run whose text does not match its hash, and one whose text is not a scenario.
  reply = ctl.resume("run-b", yaml2, hash);
  EXPECT_EQ(reply.status(), fjm::RESUME_REFUSED);
  EXPECT_NE(reply.message().to_string().find("scenario text and hash disagree"), std::string::npos)
      << reply.message().to_string();
  reply = ctl.resume("run-c", "plant: [1, 2", hash);
  EXPECT_EQ(reply.status(), fjm::RESUME_REFUSED);
  EXPECT_FALSE(reply.message().to_string().empty());
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs"), 1);
}

TEST_F(MemoryService, OrderingUnknownRunsAndRestartedIterations) {
  memory.start();
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  ASSERT_EQ(ctl.resume("r", yaml, hash).status(), fjm::RESUME_NEW_RUN);

  // Chunks before the summary: still one commit.
  ctl.send_iteration("r", make_lt(0), /*summary_first=*/false);
  fjm::LearningCommitted c;
  ASSERT_TRUE(ctl.wait_committed("r", 0, &c, 0));
  EXPECT_TRUE(c.ok()) << c.message().to_string();

  // Iteration 2 before 1: refused.
  std::size_t from = ctl.commits.size();
  ctl.send_iteration("r", make_lt(2), true, /*trace_every=*/0);
  ASSERT_TRUE(ctl.wait_committed("r", 2, &c, from));
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.message().to_string(), "iteration 2 arrives before 1 is committed");

  // Samples of a run the memory does not know: ignored, no answer.
  from = ctl.commits.size();
  ctl.send_iteration("stranger", make_lt(0));

  // Iteration 1 restarted by the controller halfway through its trace (ticks 0..500 with another
  // decimation): only the second attempt's trace is stored.
  ctl.send_trace("r", 1, 0, 500, 20);
  ctl.send_iteration("r", make_lt(1), true, 50);
  ASSERT_TRUE(ctl.wait_committed("r", 1, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_FALSE(ctl.wait_committed("stranger", 0, nullptr, 0, 500ms));
  EXPECT_EQ(count(db, "SELECT count(*) FROM traces WHERE run_id='r' AND iteration=1"),
            kN / 50 + 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs"), 1);
  // NaN u of the last trace tick is stored as NULL.
  EXPECT_EQ(count(db, "SELECT count(*) FROM traces WHERE run_id='r' AND u IS NULL"), 2);

  // Iteration 2 again, now in order and without any trace: committed after the trace grace.
  from = ctl.commits.size();
  const auto t0 = std::chrono::steady_clock::now();
  ctl.send_iteration("r", make_lt(2), true, /*trace_every=*/0);
  ASSERT_TRUE(ctl.wait_committed("r", 2, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 150ms);  // waited (default grace 200 ms)
  EXPECT_EQ(count(db, "SELECT count(*) FROM traces WHERE run_id='r' AND iteration=2"), 0);

  // An aborted iteration 3: its trace ends at the abort tick, which completes it.
  from = ctl.commits.size();
  auto fig3 = make_figures(3);
  fig3.abort_tick = 400;
  fig3.violated = true;
  ctl.send_trace("r", 3, 0, 400, 40);
  ctl.send_iteration("r", make_lt(3), fp::to_summary("r", fig3, kN + 1, 0.5), true, 0);
  ASSERT_TRUE(ctl.wait_committed("r", 3, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(count(db, "SELECT abort_tick FROM iterations WHERE run_id='r' AND iteration=3"), 400);
  EXPECT_EQ(count(db, "SELECT count(*) FROM traces WHERE run_id='r' AND iteration=3"), 11);

  // A summary with a non-finite number: rejected and counted, nothing failed (anyone
  // on the domain can write one, and a failed iteration ends the controller's run); the real
  // summary then commits the iteration.
  from = ctl.commits.size();
  auto bad = fp::to_summary("r", make_figures(4), kN + 1, 0.5);
  bad.J(std::numeric_limits<double>::infinity());
  ctl.send_iteration("r", make_lt(4), bad, true, 50);
  EXPECT_FALSE(ctl.wait_committed("r", 4, &c, from, 1s));
  ASSERT_TRUE(ctl.write_summary(fp::to_summary("r", make_figures(4), kN + 1, 0.5)));
  ASSERT_TRUE(ctl.wait_committed("r", 4, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_NE(memory.log_text().find("summary of iteration 4 has non-finite numbers (rejected)"),
            std::string::npos);
  EXPECT_EQ(count(db, "SELECT count(*) FROM iterations WHERE run_id='r'"), 5);
}

TEST_F(MemoryService, NewRunArchivesThePreviousHistory) {
  memory.start();
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  ASSERT_EQ(ctl.resume("r", yaml, hash).status(), fjm::RESUME_NEW_RUN);
  ctl.send_iteration("r", make_lt(0));
  fjm::LearningCommitted c;
  ASSERT_TRUE(ctl.wait_committed("r", 0, &c, 0));
  ASSERT_TRUE(c.ok());

  // --new-run with a text that does not match its hash: refused, and nothing is archived.
  const std::string yaml2 = scenario_text(3.0);
  auto refused = ctl.resume("r", yaml2, hash, /*new_run=*/true);
  EXPECT_EQ(refused.status(), fjm::RESUME_REFUSED);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs"), 1);

  // --new-run with another scenario: the old history is archived, not deleted.
  const auto reply = ctl.resume("r", yaml2, hash_of(yaml2), /*new_run=*/true);
  EXPECT_EQ(reply.status(), fjm::RESUME_NEW_RUN) << reply.message().to_string();
  EXPECT_EQ(reply.next_iteration(), 0);
  const std::string msg = reply.message().to_string();
  EXPECT_EQ(msg.rfind("previous history archived as r@archived-", 0), 0u) << msg;
  const std::string archived = msg.substr(std::strlen("previous history archived as "));
  EXPECT_EQ(count(db, "SELECT count(*) FROM learning WHERE run_id='" + archived + "'"), kN + 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs WHERE run_id='" + archived +
                          "' AND archived_from='r'"),
            1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM iterations WHERE run_id='r'"), 0);

  // An archived history is not resumed.
  refused = ctl.resume(archived, yaml, hash);
  EXPECT_EQ(refused.status(), fjm::RESUME_REFUSED);
  EXPECT_NE(refused.message().to_string().find("archived history of 'r'"), std::string::npos)
      << refused.message().to_string();

  // The new run starts at 0 and commits normally.
  const std::size_t from = ctl.commits.size();
  ctl.send_iteration("r", make_lt(0));
  ASSERT_TRUE(ctl.wait_committed("r", 0, &c, from));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
}

TEST_F(MemoryService, SurvivesSigkillAndResumesFromTheFile) {
  const auto lt0 = make_lt(0), lt1 = make_lt(1);
  {
    memory.start();
    Controller ctl;
    ASSERT_TRUE(ctl.wait_for_memory());
    ASSERT_EQ(ctl.resume("r", yaml, hash).status(), fjm::RESUME_NEW_RUN);
    fjm::LearningCommitted c;
    ctl.send_iteration("r", lt0);
    ASSERT_TRUE(ctl.wait_committed("r", 0, &c, 0));
    ctl.send_iteration("r", lt1);
    ASSERT_TRUE(ctl.wait_committed("r", 1, &c, 0));
    ASSERT_TRUE(c.ok());
    const int status = memory.stop(SIGKILL);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  }
  {
    SQLite::Database d(db, SQLite::OPEN_READONLY);
    EXPECT_EQ(d.execAndGet("PRAGMA integrity_check").getString(), "ok");
  }
  memory.start();
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  const auto reply = ctl.resume("r", yaml, hash);
  EXPECT_EQ(reply.status(), fjm::RESUME_RESUME) << reply.message().to_string();
  EXPECT_EQ(reply.next_iteration(), 2);
  EXPECT_EQ(reply.last_iteration(), 1);
  fjm::LearningTrajectory back;
  ASSERT_TRUE(restored(ctl, "r", 1, &back, 0));
  EXPECT_TRUE(same_bits(back.theta, lt1.theta));
  EXPECT_TRUE(same_bits(back.delta, lt1.delta));

  // And it carries on.
  fjm::LearningCommitted c;
  ctl.send_iteration("r", make_lt(2));
  ASSERT_TRUE(ctl.wait_committed("r", 2, &c, 0));
  EXPECT_TRUE(c.ok()) << c.message().to_string();

  // SIGTERM: a clean exit with the totals in the log.
  const int status = memory.stop(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(memory.log_text().find("totals:"), std::string::npos);
  fjm::LearningStore store(db, /*read_only=*/true);
  EXPECT_EQ(store.integrity_check(), "ok");
  EXPECT_EQ(store.last_committed("r"), 2);
}

// The resume of a paper-sized iteration (30001 ticks: 61 chunks of 48 kB): prints the time from
// the request to the last restore chunk.
TEST_F(MemoryService, ResumeOfA30001TickIteration) {
  const std::string big = scenario_text(2.0, "{T: 3.0, dt: 0.0001, Ts: 2.5, iterations: 5}");
  const auto sc = fjm::parse_scenario(big);
  const int n = sc.timing.ticks();
  ASSERT_EQ(n, 30000);
  const auto lt = make_lt(0, n);
  {
    fjm::LearningStore store(db);
    fjm::RunInfo info;
    info.run_id = "big";
    info.scenario_name = sc.name;
    info.method = "M1";
    info.scenario_yaml = big;
    info.scenario_hash = fjm::scenario_hash_hex(sc);
    info.n_ticks = n;
    info.dt = sc.timing.dt;
    info.iterations_planned = 5;
    store.create_run(info);
    store.commit_iteration("big", make_figures(0), lt, {}, 0);
  }
  memory.start();
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  const auto t0 = std::chrono::steady_clock::now();
  const auto reply = ctl.resume("big", big, fjm::scenario_hash_hex(sc));
  EXPECT_EQ(reply.status(), fjm::RESUME_RESUME) << reply.message().to_string();
  EXPECT_EQ(reply.next_iteration(), 1);
  EXPECT_EQ(reply.n_ticks(), n);
  const auto t_reply = std::chrono::steady_clock::now();
  fjm::LearningTrajectory back;
  ASSERT_TRUE(restored(ctl, "big", 0, &back, 0, n));
  const auto t_done = std::chrono::steady_clock::now();
  EXPECT_TRUE(same_bits(back.theta, lt.theta));
  EXPECT_TRUE(same_bits(back.delta, lt.delta));
  using ms = std::chrono::duration<double, std::milli>;
  std::printf("[ timing ] resume of a 30001-tick iteration: reply after %.1f ms, all %zu restore "
              "chunks after %.1f ms\n",
              ms(t_reply - t0).count(), ctl.restores.size(), ms(t_done - t0).count());
  const std::string log = memory.log_text();
  const auto at = log.find("restored iteration");
  if (at != std::string::npos)
    std::printf("[ timing ] memory: %s\n", log.substr(at, log.find('\n', at) - at).c_str());
}

// Junk samples of iterations that never complete were buffered for ever
// (fjm-memory's RSS 21 MB -> 115 MB after 200 chunks of 200 iterations, 209 MB after 200 tracking
// errors of 200 iterations, on a 10 001-tick run). Now at most a window of iterations is
// buffered: the RSS stays bounded (goal < 64 MB), and the real iteration still commits.
TEST_F(MemoryService, FloodOfJunkSamplesKeepsTheMemoryBounded) {
  const std::string text = scenario_text(2.0, "{T: 1.0, dt: 0.0001, Ts: 0.9, iterations: 500}");
  const int n = fjm::parse_scenario(text).timing.ticks();
  ASSERT_EQ(n, 10000);
  memory.start("info");
  Controller ctl;
  ctl.last_tick_ = n;
  ASSERT_TRUE(ctl.wait_for_memory());
  ASSERT_EQ(ctl.resume("flood", text, hash_of(text)).status(), fjm::RESUME_NEW_RUN);
  std::this_thread::sleep_for(500ms);
  const auto [rss0, hwm0] = rss_kb(memory.pid());
  ASSERT_GT(rss0, 0);

  // 200 tracking errors of 200 iterations, then 200 well-formed chunks of 200 other iterations.
  for (int k = 1; k <= 200; ++k) {
    fjm::TrackingSample s{};
    s.tick = 10;
    s.t = 0.001;
    ASSERT_TRUE(ctl.write_tracking(fp::to_tracking_error("flood", k, s)));
  }
  const auto junk = make_lt(0, n);
  for (int k = 201; k <= 400; ++k) {
    auto c = fp::to_chunks("flood", junk)[0];
    c.iteration(k);
    ASSERT_TRUE(ctl.write_chunk(c));
  }
  // The real iteration 0 afterwards: its commit says the flood was handled (one chunk writer).
  const auto lt = make_lt(0, n);
  const std::size_t from = ctl.commits.size();
  ctl.send_trace("flood", 0, 0, n, 100);
  ASSERT_TRUE(ctl.write_summary(fp::to_summary("flood", make_figures(0), n + 1, 0.5)));
  for (const auto& c : fp::to_chunks("flood", lt)) ASSERT_TRUE(ctl.write_chunk(c));
  fjm::LearningCommitted c;
  ASSERT_TRUE(ctl.wait_committed("flood", 0, &c, from, 60s));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(c.checksum(), fjm::checksum(lt));
  std::this_thread::sleep_for(1s);
  const auto [rss1, hwm1] = rss_kb(memory.pid());
  std::printf("[ rss ] fjm-memory: %.1f MB after the resume; %.1f MB (peak %.1f MB) after 200 "
              "tracking errors and 200 learning chunks of 400 iterations that never complete\n",
              rss0 / 1024.0, rss1 / 1024.0, hwm1 / 1024.0);
  EXPECT_LT(rss1, 64 * 1024) << "fjm-memory RSS " << rss1 << " kB";
  EXPECT_LT(rss1 - rss0, 32 * 1024) << "fjm-memory grew by " << (rss1 - rss0) << " kB";
  const int status = memory.stop(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  const std::string log = memory.log_text();
  EXPECT_NE(log.find("out of range"), std::string::npos);  // counted in the totals line
}

// fjm::LearningChunk as an unbounded type (the IDL before its bounds, or a hostile writer): the
// same name and encoding, its payload as large as the sample.
class UnboundedChunkType : public eprosima::fastdds::dds::TopicDataType {
 public:
  UnboundedChunkType() {
    setName("fjm::LearningChunk");
    m_typeSize = 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->max_size);
    eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    payload->encapsulation =
        ser.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
    ser.serialize_encapsulation();
    try {
      static_cast<fjm::LearningChunk*>(data)->serialize(ser);
    } catch (eprosima::fastcdr::exception::NotEnoughMemoryException&) {
      return false;
    }
    payload->length = static_cast<uint32_t>(ser.getSerializedDataLength());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] {
      return static_cast<uint32_t>(
                 fjm::LearningChunk::getCdrSerializedSize(*static_cast<fjm::LearningChunk*>(data))) +
             4u;
    };
  }
  void* createData() override { return new fjm::LearningChunk(); }
  void deleteData(void* data) override { delete static_cast<fjm::LearningChunk*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
  bool is_bounded() const override { return false; }
};

// One learning chunk of 80 MB (count 1, 10 million theta values) left
// fjm-memory at 294 MB (here: 19 -> 98 MB, peak 254 MB). With the bounded type its reader drops
// a sample larger than the bound before it is reassembled; the real iteration still commits.
TEST_F(MemoryService, OversizedChunkIsDroppedAndTheMemoryStaysSmall) {
  memory.start("info");
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  ASSERT_EQ(ctl.resume("big", yaml, hash).status(), fjm::RESUME_NEW_RUN);
  std::this_thread::sleep_for(500ms);
  const auto [rss0, hwm0] = rss_kb(memory.pid());
  fjm::LearningChunk c = fp::to_chunks("big", make_lt(0))[0];
  c.count(1);
  c.theta().assign(10'000'000, 0.5);
  c.delta().assign(1, 0.5);
  // The project's own writer refuses it (bounded type) ...
  EXPECT_FALSE(ctl.write_chunk(c));
  {
    // ... a writer of the unbounded type sends it.
    ft::Participant hostile(test_domain(), FJM_PROFILE_FILE);
    ft::Writer<fjm::LearningChunk, UnboundedChunkType> w(
        hostile, fjm::TOPIC_LEARNING_CHUNK, ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK));
    ASSERT_TRUE(w.wait_for_matched(kWait));
    ASSERT_TRUE(w.write(c));
    w.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(60, 0));
  }
  c = {};
  const auto lt = make_lt(0);
  const std::size_t from = ctl.commits.size();
  ctl.send_iteration("big", lt);
  fjm::LearningCommitted done;
  ASSERT_TRUE(ctl.wait_committed("big", 0, &done, from, 60s));
  EXPECT_TRUE(done.ok()) << done.message().to_string();
  EXPECT_EQ(done.checksum(), fjm::checksum(lt));
  std::this_thread::sleep_for(1s);
  const auto [rss1, hwm1] = rss_kb(memory.pid());
  std::printf("[ rss ] fjm-memory: %.1f MB after the resume; %.1f MB (peak %.1f MB) after one "
              "80 MB learning chunk\n",
              rss0 / 1024.0, rss1 / 1024.0, hwm1 / 1024.0);
  EXPECT_LT(rss1, 64 * 1024) << "fjm-memory RSS " << rss1 << " kB";
  EXPECT_LT(hwm1, 64 * 1024) << "fjm-memory peak RSS " << hwm1 << " kB";
  const int status = memory.stop(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  const std::string log = memory.log_text();
  std::printf("[ dropped ] %s\n", log.find("lost before delivery") != std::string::npos
                                       ? "the reader reported the sample lost"
                                       : "no SampleLost / SampleRejected status");
}

// One chunk whose count does not match its sequences, for the iteration the
// controller is about to commit, was answered with LearningCommitted ok = false (the controller
// then exits 5). Now it is rejected and counted, and the real iteration commits.
TEST_F(MemoryService, MalformedChunkFailsNothing) {
  memory.start("info");
  Controller ctl;
  ASSERT_TRUE(ctl.wait_for_memory());
  ASSERT_EQ(ctl.resume("r", yaml, hash).status(), fjm::RESUME_NEW_RUN);
  auto bad = fp::to_chunks("r", make_lt(0))[1];
  bad.count(bad.count() - 3);
  ASSERT_TRUE(ctl.write_chunk(bad));
  auto overflow = bad;
  overflow.first_tick(2147483647);  // defect 1: SIGSEGV before
  overflow.count(1);
  overflow.theta().resize(fjm::kRules);
  overflow.delta().resize(1);
  ASSERT_TRUE(ctl.write_chunk(overflow));
  EXPECT_FALSE(ctl.wait_committed("r", 0, nullptr, 0, 1s));
  const auto lt = make_lt(0);
  ctl.send_iteration("r", lt);
  fjm::LearningCommitted c;
  ASSERT_TRUE(ctl.wait_committed("r", 0, &c, 0));
  EXPECT_TRUE(c.ok()) << c.message().to_string();
  EXPECT_EQ(c.checksum(), fjm::checksum(lt));
  const int status = memory.stop(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(memory.log_text().find("2 malformed"), std::string::npos) << memory.log_text();
}
