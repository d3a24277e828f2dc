// fjm/app/realtime.hpp: the flags (--rt-priority, --cpu, --spin-us), apply() with refusals
// injected (warning + normal scheduling, never an exit) and with the real kernel in a child
// process that has no privilege (setuid nobody, rtprio limit 0), the inheritance of SCHED_FIFO by
// threads created afterwards (where permitted), the deadline arithmetic and the periodic wait.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>

#include "fjm/app/realtime.hpp"

namespace fjm::app::rt {
namespace {

// --- flags ---------------------------------------------------------------------------------------
TEST(Realtime, ParsesCpuLists) {
  EXPECT_EQ(parse_cpu_list("1"), (std::vector<int>{1}));
  EXPECT_EQ(parse_cpu_list("0,1"), (std::vector<int>{0, 1}));
  EXPECT_EQ(parse_cpu_list("3,1,1"), (std::vector<int>{1, 3}));
  EXPECT_EQ(parse_cpu_list("0-2,5"), (std::vector<int>{0, 1, 2, 5}));
  for (const char* bad : {"", "a", "1,", ",1", "1-", "-1", "2-1", "1,,2", "0x1", "1 ", "99999"})
    EXPECT_THROW(parse_cpu_list(bad), std::invalid_argument) << "'" << bad << "'";
}

struct Parsed {
  Options o;
  bool ok = true;
};

Parsed parse(std::vector<std::string> args, bool spin = true) {
  CLI::App app;
  Parsed p;
  add_options(app, p.o, spin);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    p.ok = false;
  }
  return p;
}

TEST(Realtime, Flags) {
  const Parsed d = parse({});
  EXPECT_TRUE(d.ok);
  EXPECT_EQ(d.o.priority, 0);
  EXPECT_TRUE(d.o.cpus.empty());
  EXPECT_EQ(d.o.spin_us, 50);
  const Parsed p = parse({"--rt-priority", "50", "--cpu", "0-1", "--spin-us", "20"});
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.o.priority, 50);
  EXPECT_EQ(p.o.cpus, (std::vector<int>{0, 1}));
  EXPECT_EQ(p.o.spin_us, 20);
  EXPECT_FALSE(parse({"--rt-priority", "100"}).ok);
  EXPECT_FALSE(parse({"--rt-priority", "-1"}).ok);
  EXPECT_FALSE(parse({"--cpu", "x"}).ok);  // a usage error, not an uncaught exception
  EXPECT_FALSE(parse({"--spin-us", "20000"}).ok);
  EXPECT_FALSE(parse({"--spin-us", "20"}, /*spin=*/false).ok);  // only where a periodic loop runs
}

// --- apply() with injected system calls ---------------------------------------------------------
struct Calls {
  int fifo = 0, affinity = 0, lock = 0;
  int fifo_priority = -1;
  cpu_set_t set{};
  int fifo_result = 0, affinity_result = 0, lock_result = 0;
  bool may_lock = true;
};
Calls g;

Syscalls fake() {
  return Syscalls{
      [](int p) { ++g.fifo; g.fifo_priority = p; return g.fifo_result; },
      [](const cpu_set_t& s) { ++g.affinity; g.set = s; return g.affinity_result; },
      [] { ++g.lock; return g.lock_result; },
      [] { return g.may_lock; },
      [] { return 2; },
  };
}

TEST(Realtime, ApplySetsWhatWasAsked) {
  g = Calls{};
  Options o;
  o.priority = 40;
  o.cpus = {1};
  const Applied a = apply(o, "test", fake());
  EXPECT_TRUE(a.fifo);
  EXPECT_TRUE(a.locked);
  EXPECT_TRUE(a.pinned);
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_EQ(g.fifo_priority, 40);
  EXPECT_EQ(CPU_COUNT(&g.set), 1);
  EXPECT_TRUE(CPU_ISSET(1, &g.set));
}

TEST(Realtime, NothingAskedNothingCalled) {
  g = Calls{};
  const Applied a = apply(Options{}, "test", fake());
  EXPECT_FALSE(a.fifo || a.locked || a.pinned);
  EXPECT_EQ(g.fifo + g.affinity + g.lock, 0);
  EXPECT_TRUE(a.warnings.empty());
}

TEST(Realtime, RefusedSchedulerFallsBackWithOneWarning) {
  g = Calls{};
  g.fifo_result = EPERM;
  Options o;
  o.priority = 50;
  const Applied a = apply(o, "test", fake());  // no throw, no exit
  EXPECT_FALSE(a.fifo);
  EXPECT_TRUE(a.locked);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("SCHED_FIFO refused"), std::string::npos) << a.warnings[0];
  EXPECT_NE(a.warnings[0].find("normal scheduling"), std::string::npos) << a.warnings[0];
  EXPECT_NE(a.warnings[0].find("CAP_SYS_NICE"), std::string::npos) << a.warnings[0];
}

TEST(Realtime, MemoryNotLockedUnderAFiniteLimitOrARefusal) {
  g = Calls{};
  g.may_lock = false;
  Options o;
  o.priority = 10;
  Applied a = apply(o, "test", fake());
  EXPECT_FALSE(a.locked);
  EXPECT_EQ(g.lock, 0);  // MCL_FUTURE under a finite limit would fail later allocations
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("memlock"), std::string::npos);
  EXPECT_TRUE(a.fifo);
  g = Calls{};
  g.lock_result = ENOMEM;
  a = apply(o, "test", fake());
  EXPECT_FALSE(a.locked);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("mlockall refused"), std::string::npos);
}

TEST(Realtime, AffinityRefusedOrUnknownCpus) {
  g = Calls{};
  Options o;
  o.cpus = {1, 7};  // the fake host has CPUs 0-1
  Applied a = apply(o, "test", fake());
  EXPECT_TRUE(a.pinned);
  EXPECT_EQ(CPU_COUNT(&g.set), 1);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("--cpu 7"), std::string::npos) << a.warnings[0];
  g = Calls{};
  o.cpus = {9};
  a = apply(o, "test", fake());
  EXPECT_FALSE(a.pinned);
  EXPECT_EQ(g.affinity, 0);
  g = Calls{};
  g.affinity_result = EINVAL;
  o.cpus = {0};
  a = apply(o, "test", fake());
  EXPECT_FALSE(a.pinned);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("refused"), std::string::npos);
}

// --- the real kernel ----------------------------------------------------------------------------
// In a child without privilege (as root: setuid nobody, which drops every capability; the
// rtprio limit set to 0): SCHED_FIFO is refused and the process keeps running normally.
TEST(Realtime, RealRefusalWithoutPrivilegeFallsBack) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    rlimit zero{0, 0};
    setrlimit(RLIMIT_RTPRIO, &zero);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(10);
    Options o;
    o.priority = 30;
    const Applied a = apply(o, "test");
    if (a.fifo) _exit(11);
    if (sched_getscheduler(0) != SCHED_OTHER) _exit(12);
    if (a.warnings.empty()) _exit(13);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setuid failed, 11 FIFO granted, 12 policy changed, 13 no warning";
}

// Where permitted (root or CAP_SYS_NICE): a thread created after apply() runs SCHED_FIFO at the
// priority (as Fast DDS's threads, created with the participant after it), pinned likewise.
TEST(Realtime, ThreadsCreatedAfterApplyInheritFifo) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    Options o;
    o.priority = 3;
    o.cpus = {0};
    const Applied a = apply(o, "test");
    if (!a.fifo) _exit(77);  // not permitted here
    int policy = -1;
    sched_param p{};
    cpu_set_t set;
    CPU_ZERO(&set);
    std::thread([&] {
      pthread_getschedparam(pthread_self(), &policy, &p);
      pthread_getaffinity_np(pthread_self(), sizeof(set), &set);
    }).join();
    _exit(policy == SCHED_FIFO && p.sched_priority == 3 && CPU_COUNT(&set) == 1 && CPU_ISSET(0, &set) ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "SCHED_FIFO not permitted here";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// --- deadline arithmetic ------------------------------------------------------------------------
TEST(Realtime, DeadlineArithmetic) {
  auto ts = [](time_t s, long ns) {
    timespec t{};
    t.tv_sec = s;
    t.tv_nsec = ns;
    return t;
  };
  auto eq = [](const timespec& a, const timespec& b) { return a.tv_sec == b.tv_sec && a.tv_nsec == b.tv_nsec; };
  EXPECT_TRUE(eq(add_ns(ts(1, 999'999'999), 1), ts(2, 0)));
  EXPECT_TRUE(eq(add_ns(ts(1, 999'800'000), 200'000), ts(2, 0)));  // one 5 kHz period
  EXPECT_TRUE(eq(add_ns(ts(5, 10), -50'000), ts(4, 999'950'010)));
  EXPECT_TRUE(eq(add_ns(ts(5, 500'000'000), 3'700'000'000), ts(9, 200'000'000)));
  EXPECT_TRUE(eq(add_ns(ts(5, 500'000'000), -2'600'000'000), ts(2, 900'000'000)));
  EXPECT_EQ(diff_ns(ts(2, 0), ts(1, 999'999'999)), 1);
  EXPECT_EQ(diff_ns(ts(1, 0), ts(2, 500)), -1'000'000'500);
  EXPECT_TRUE(eq(sleep_target(ts(10, 20'000), 50'000), ts(9, 999'970'000)));
  EXPECT_TRUE(eq(sleep_target(ts(10, 20'000), 0), ts(10, 20'000)));
  // 5000 periods of 0.2 ms from any start land exactly 1 s later (no drift of the grid).
  timespec t = ts(100, 123'456'789);
  for (int i = 0; i < 5000; ++i) t = add_ns(t, 200'000);
  EXPECT_TRUE(eq(t, ts(101, 123'456'789)));
}

TEST(Realtime, PeriodicTimerKeepsAnAbsoluteGrid) {
  PeriodicTimer timer(1'000'000, 100'000);  // 1 ms, 0.1 ms spin
  const timespec start = timer.deadline();
  for (int k = 1; k <= 20; ++k) {
    const std::int64_t late = timer.wait();
    const timespec now = monotonic_now();
    EXPECT_GE(late, 0);
    EXPECT_GE(diff_ns(now, timer.deadline()), 0) << "woke before deadline " << k;
    EXPECT_EQ(diff_ns(timer.deadline(), start), k * 1'000'000LL);
  }
  // A late period: wait() returns at once, the grid is kept (the next deadline is not shifted).
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(timer.wait(), 3'000'000);
  EXPECT_EQ(diff_ns(timer.deadline(), start), 21 * 1'000'000LL);
  // due(): the deadline on steady_clock (the nodes' clock), which is CLOCK_MONOTONIC.
  EXPECT_EQ(timer.due().time_since_epoch().count(),
            std::int64_t(timer.deadline().tv_sec) * kNsPerS + timer.deadline().tv_nsec);
  const timespec m0 = monotonic_now();
  const auto s = std::chrono::steady_clock::now();
  const timespec m1 = monotonic_now();
  EXPECT_LE(std::int64_t(m0.tv_sec) * kNsPerS + m0.tv_nsec, s.time_since_epoch().count());
  EXPECT_GE(std::int64_t(m1.tv_sec) * kNsPerS + m1.tv_nsec, s.time_since_epoch().count());
  // restart_at(t): the next deadline is t + period, whether t lies ahead or behind.
  const auto t0 = std::chrono::steady_clock::now();
  timer.restart_at(t0 - std::chrono::milliseconds(10));
  EXPECT_GE(timer.wait(), 8'000'000);  // 10 ms ago + 1 ms: at once, 9 ms late
  EXPECT_EQ(timer.due(), t0 - std::chrono::milliseconds(9));
  timer.restart_at(t0 + std::chrono::milliseconds(2));
  EXPECT_GE(timer.wait(), 0);
  EXPECT_EQ(timer.due(), t0 + std::chrono::milliseconds(3));
  EXPECT_GE(std::chrono::steady_clock::now(), t0 + std::chrono::milliseconds(3));
  // restart(): the grid starts anew from now (bounded by two readings: no timing assumption).
  const timespec r0 = monotonic_now();
  timer.restart();
  const timespec r1 = monotonic_now();
  EXPECT_GE(diff_ns(timer.deadline(), r0), 0);
  EXPECT_LE(diff_ns(timer.deadline(), r1), 0);
}

}  // namespace
}  // namespace fjm::app::rt
