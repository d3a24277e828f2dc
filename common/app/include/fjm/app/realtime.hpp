// Linux real-time helpers of the services (fjm-plant, fjm-controller):
//   --rt-priority N  SCHED_FIFO at N for the process's threads, set before the DDS participant is
//                    created so that Fast DDS's threads (receive, event) inherit it; with it,
//                    mlockall(MCL_CURRENT | MCL_FUTURE) (skipped, with a warning, under a finite
//                    memlock limit without CAP_IPC_LOCK: MCL_FUTURE would make later
//                    allocations fail once the limit is reached);
//   --cpu LIST       CPU affinity ("1", "0,1", "0-1");
//   --spin-us US     the periodic loop sleeps to deadline - US, then spins on CLOCK_MONOTONIC.
// Where the kernel refuses (EPERM: no CAP_SYS_NICE, rtprio limit 0; EINVAL), each step logs one
// warning line and the process runs on with normal scheduling: never an exit.
//
// The periodic wait (PeriodicTimer) keeps an absolute grid on CLOCK_MONOTONIC: deadline k is
// start + k * period, whatever the lateness of the wake-ups; the arithmetic is plain functions
// (add_ns, sleep_target) so that it is tested without a clock.
#pragma once

#include <sched.h>
#include <time.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fjm/nodes/latency_histogram.hpp"

namespace fjm::app::rt {

struct Options {
  int priority = 0;       // 0: normal scheduling (SCHED_OTHER); 1..99: SCHED_FIFO
  std::vector<int> cpus;  // empty: no affinity set
  int spin_us = 50;       // PeriodicTimer: the busy wait before each deadline
};

// Adds --rt-priority, --cpu and (with spin) --spin-us to app.
void add_options(CLI::App& app, Options& o, bool spin = false);

// "2" -> {2}; "0,1" -> {0, 1}; "0-2,5" -> {0, 1, 2, 5} (sorted, unique). Throws
// std::invalid_argument naming the bad part (CLI11 turns it into a usage error, exit 2).
std::vector<int> parse_cpu_list(const std::string& text);

// The system calls apply() makes, replaceable in tests (to inject a refusal). Each returns 0 or
// an errno value.
struct Syscalls {
  int (*set_fifo)(int priority);             // the calling thread (inherited by later threads)
  int (*set_affinity)(const cpu_set_t& set);  // the calling thread (inherited likewise)
  int (*lock_memory)();                       // mlockall(MCL_CURRENT | MCL_FUTURE)
  bool (*may_lock_all)();                     // memlock unlimited or CAP_IPC_LOCK
  int (*max_cpu)();                           // the number of configured CPUs
};
const Syscalls& linux_syscalls();

struct Applied {
  bool fifo = false;    // SCHED_FIFO at the asked priority
  bool pinned = false;  // the affinity was set
  bool locked = false;  // mlockall succeeded
  std::vector<std::string> warnings;  // one line each (already logged by apply)
};

// Call in main() before the DDS participant is created (threads created later inherit the
// policy, priority and affinity of the calling thread). Logs one info line of what was set and
// one warning per refusal; never throws for a refusal.
Applied apply(const Options& o, const std::string& service, const Syscalls& sys = linux_syscalls());

// The calling thread to SCHED_FIFO at priority (e.g. the plant's period thread one below the
// receive threads, so that a command arriving while it spins preempts it). 0 or an errno.
int set_thread_fifo(int priority);

// --- deadline arithmetic (CLOCK_MONOTONIC timespecs) -----------------------------------------
constexpr std::int64_t kNsPerS = 1000000000;
timespec add_ns(timespec t, std::int64_t ns);          // normalised (0 <= tv_nsec < 1e9)
std::int64_t diff_ns(const timespec& a, const timespec& b);  // a - b
// Where to sleep to before spinning up to deadline.
timespec sleep_target(const timespec& deadline, std::int64_t spin_ns);
timespec monotonic_now();

// An absolute grid of deadlines at period_ns: wait() returns at the next deadline (sleeping to
// deadline - spin, then spinning), or at once when it is already past (a late period is run at
// once: the grid is kept, never shifted). restart() starts the grid anew from now.
class PeriodicTimer {
 public:
  PeriodicTimer(std::int64_t period_ns, std::int64_t spin_ns);
  void restart();
  // The grid anew from t (on steady_clock, the nodes' clock): the next deadline is t + period.
  void restart_at(std::chrono::steady_clock::time_point t);
  // Waits for the next deadline; returns how late the wake-up was, in ns (>= 0).
  std::int64_t wait();
  const timespec& deadline() const { return next_; }
  // deadline() on std::chrono::steady_clock (CLOCK_MONOTONIC in libstdc++), as nodes take it.
  std::chrono::steady_clock::time_point due() const {
    return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(
        std::int64_t(next_.tv_sec) * kNsPerS + std::int64_t(next_.tv_nsec)));
  }

 private:
  std::int64_t period_ns_, spin_ns_;
  timespec next_{};
};

// The periodic (realtime) thread of a service at period dt s: with --rt-priority N (N >= 2) the
// calling thread goes to SCHED_FIFO N - 1, below the DDS receive threads (N), so that a sample
// arriving while it spins preempts it; returns its timer (spin: --spin-us).
PeriodicTimer periodic_thread(const Options& o, double dt);

// h as "us count" lines (the nonzero bins) into path; a file that cannot be written: a warning.
void write_histogram(const std::string& path, const nodes::LatencyHistogram& h);

}  // namespace fjm::app::rt
