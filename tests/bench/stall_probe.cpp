// fjm-stall-probe: how often this machine takes a CPU away from a thread that never sleeps.
//
// One thread per CPU in --cpu spins on CLOCK_MONOTONIC for --seconds and records every gap
// between two consecutive clock reads longer than the smallest threshold: time the thread did not
// run although it never blocked (the hypervisor's preemption of the vCPU, interrupts, kernel
// work, or higher-priority threads). A real-time period can not be kept through such a gap, so
// the share of periods touched by gaps longer than the slack (period - command latency) is a floor
// of the late commands the real-time mode can reach on this machine, whatever the software does.
//
// Per CPU and threshold X it reports the gaps longer than X, the share of the periods (a grid of
// --period-us from the start) that such a gap overlaps, and the time lost in them; the "any" row
// counts a period once when a gap overlaps it on any of the CPUs (a command path that needs both
// CPUs). With --rt-priority N the threads run SCHED_FIFO at N. A FIFO thread that spun without a
// break would meet the kernel's real-time throttling (kernel.sched_rt_runtime_us, 950 ms per
// second by default: the CPU taken for the other 50 ms, which would show as gaps) or, with
// throttling off, starve everything else; so they sleep --pause-ms (200) in every second, and the
// periods inside a pause are not counted. It warns when the pause is shorter than the throttled
// part of a second, and refuses FIFO without pauses on every online CPU with throttling off.
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "fjm/app/realtime.hpp"
#include "fjm/cli/cli.hpp"

namespace {

using fjm::app::rt::diff_ns;
using fjm::app::rt::monotonic_now;

struct Probe {
  int cpu = 0;
  std::vector<std::uint64_t> gaps, lost_ns;  // per threshold
  std::vector<std::uint8_t> hit;             // per period: bit k when a gap > threshold k overlaps
  std::vector<std::uint8_t> seen;            // per period: 1 unless it lay inside a pause
  std::int64_t max_gap_ns = 0, spun_ns = 0;
  int error = 0;  // errno of the affinity or priority call
};

// pause_ns > 0: after every 1 s - pause_ns of spinning the thread sleeps pause_ns; the periods
// wholly inside a pause are not seen (and the wake-up is no gap).
void spin(Probe& p, const std::vector<std::int64_t>& th, std::int64_t period_ns,
          std::int64_t run_ns, int priority, std::int64_t pause_ns) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(p.cpu, &set);
  if (int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set)) {
    p.error = e;
    return;
  }
  if (priority > 0)
    if (int e = fjm::app::rt::set_thread_fifo(priority)) {
      p.error = e;
      return;
    }
  const std::size_t top = p.hit.size() - 1;
  auto period_of = [&](std::int64_t t) {
    return std::min<std::size_t>(std::size_t(t / period_ns), top);
  };
  const std::int64_t burst_ns = pause_ns > 0 ? fjm::app::rt::kNsPerS - pause_ns : run_ns;
  const timespec t0 = monotonic_now();
  std::int64_t prev = 0, burst_end = burst_ns;
  std::size_t last_q = 0;
  p.seen[0] = 1;
  while (prev < run_ns) {
    const std::int64_t t = diff_ns(monotonic_now(), t0);
    const std::int64_t g = t - prev;
    if (g > th[0]) {
      p.max_gap_ns = std::max(p.max_gap_ns, g);
      for (std::size_t k = 0; k < th.size() && g > th[k]; ++k) {
        ++p.gaps[k];
        p.lost_ns[k] += std::uint64_t(g);
        for (std::size_t q = period_of(prev); q <= period_of(t); ++q) p.hit[q] |= 1u << k;
      }
    }
    for (const std::size_t q = period_of(t); last_q < q;) p.seen[++last_q] = 1;
    prev = t;
    if (t >= burst_end && t < run_ns) {
      const timespec pause{time_t(pause_ns / fjm::app::rt::kNsPerS),
                           long(pause_ns % fjm::app::rt::kNsPerS)};
      clock_nanosleep(CLOCK_MONOTONIC, 0, &pause, nullptr);
      prev = diff_ns(monotonic_now(), t0);
      last_q = period_of(prev);
      p.seen[last_q] = 1;
      burst_end = prev + burst_ns;
    }
  }
  p.spun_ns = prev;
}

std::string read_first_line(const std::string& path) {
  std::ifstream f(path);
  std::string s;
  std::getline(f, s);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-stall-probe: spins one thread per CPU on CLOCK_MONOTONIC and reports the gaps in which "
      "it did not run (the machine's floor for the real-time mode's late commands)"};
  double seconds = 10;
  std::string cpus_text;  // default: every CPU this process may run on
  {
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    if (sched_getaffinity(0, sizeof allowed, &allowed) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &allowed)) cpus_text += (cpus_text.empty() ? "" : ",") + std::to_string(c);
    if (cpus_text.empty()) cpus_text = "0";
  }
  int period_us = 200, priority = 0;
  std::vector<int> thresholds_us{20, 50, 100, 200, 1000};
  bool json = false;
  app.add_option("--seconds", seconds, "how long each thread spins")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  app.add_option(
         "--cpu", cpus_text,
         "the CPUs to probe, one spinning thread each (\"0\", \"0,1\", \"0-1\"; default: those\n"
         "this process may run on)")
      ->capture_default_str();
  app.add_option("--period-us", period_us, "the period grid the gaps are counted on (200: 5 kHz)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--thresholds-us", thresholds_us, "gap lengths to count (ascending)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_option("--rt-priority", priority,
                 "SCHED_FIFO priority of the spinning threads (0: normal)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  int pause_ms = -1;
  app.add_option("--pause-ms", pause_ms,
                 "sleep this long in every second of spinning, so that real-time throttling never "
                 "takes the CPU and other tasks keep a share (default: 200 with --rt-priority, "
                 "else 0); the periods inside a pause are not counted")
      ->check(CLI::Range(0, 900));
  app.add_flag("--json", json, "one JSON object per CPU (and one for any CPU) instead of a table");
  fjm::add_exit_code_footer(app);
  if (int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  if (!std::is_sorted(thresholds_us.begin(), thresholds_us.end()) || thresholds_us.size() > 8) {
    std::cerr << "--thresholds-us: at most 8 values, ascending\n";
    return fjm::kExitUsage;
  }
  std::vector<int> cpus;
  try {
    cpus = fjm::app::rt::parse_cpu_list(cpus_text);
  } catch (const std::exception& e) {
    std::cerr << "--cpu: " << e.what() << "\n";
    return fjm::kExitUsage;
  }
  if (pause_ms < 0) pause_ms = priority > 0 ? 200 : 0;
  const std::string throttle = read_first_line("/proc/sys/kernel/sched_rt_runtime_us");
  const std::string rt_period = read_first_line("/proc/sys/kernel/sched_rt_period_us");
  if (priority > 0 && throttle != "-1" && !throttle.empty() && !rt_period.empty() &&
      std::stol(rt_period) - std::stol(throttle) > 1000L * pause_ms)
    std::cerr << "warning: real-time throttling (kernel.sched_rt_runtime_us = " << throttle
              << " of " << rt_period
              << ") takes a spinning SCHED_FIFO thread's CPU for longer than "
              << "--pause-ms " << pause_ms << ", and that shows as gaps here\n";
  if (priority > 0 && pause_ms == 0 && throttle == "-1" &&
      long(cpus.size()) >= sysconf(_SC_NPROCESSORS_ONLN)) {
    std::cerr << "--rt-priority with real-time throttling off (kernel.sched_rt_runtime_us = -1) on "
                 "every online CPU without --pause-ms would starve the whole machine for "
                 "--seconds: leave a CPU out of --cpu, or pause\n";
    return fjm::kExitUsage;
  }

  const std::int64_t period_ns = std::int64_t(period_us) * 1000;
  const std::int64_t run_ns = std::int64_t(seconds * 1e9);
  std::vector<std::int64_t> th;
  for (int x : thresholds_us) th.push_back(std::int64_t(x) * 1000);
  const std::size_t periods = std::size_t(run_ns / period_ns) + 2;
  std::vector<Probe> probes(cpus.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    probes[i].cpu = cpus[i];
    probes[i].gaps.assign(th.size(), 0);
    probes[i].lost_ns.assign(th.size(), 0);
    probes[i].hit.assign(periods, 0);
    probes[i].seen.assign(periods, 0);
  }
  if (!json)
    std::cerr << "spinning on CPU " << cpus_text << " for " << seconds << " s ("
              << (priority > 0 ? "SCHED_FIFO " + std::to_string(priority)
                               : std::string("normal scheduling"))
              << ")\n";
  for (auto& p : probes)
    threads.emplace_back(spin, std::ref(p), std::cref(th), period_ns, run_ns, priority,
                         std::int64_t(pause_ms) * 1000000);
  for (auto& t : threads) t.join();
  for (const auto& p : probes)
    if (p.error) {
      std::cerr << "CPU " << p.cpu << ": " << (priority > 0 ? "affinity or SCHED_FIFO" : "affinity")
                << " refused: " << std::strerror(p.error) << "\n";
      return fjm::kExitError;
    }

  // The periods every probe ran through (the shortest run), and the union over the probes of
  // their hits, on the periods all of them saw.
  std::size_t n = periods;
  for (const auto& p : probes) n = std::min(n, std::size_t(p.spun_ns / period_ns));
  std::vector<std::uint8_t> any(n, 0), seen_by_all(n, 1);
  for (const auto& p : probes)
    for (std::size_t q = 0; q < n; ++q) {
      any[q] |= p.hit[q];
      seen_by_all[q] &= p.seen[q];
    }
  auto observed = [&](const std::vector<std::uint8_t>& seen) {
    std::size_t c = 0;
    for (std::size_t q = 0; q < n; ++q) c += seen[q];
    return c;
  };
  auto share = [&](const std::vector<std::uint8_t>& hit, const std::vector<std::uint8_t>& seen,
                   std::size_t k) {
    std::size_t c = 0;
    for (std::size_t q = 0; q < n; ++q) c += seen[q] & (hit[q] >> k) & 1u;
    const std::size_t m = observed(seen);
    return m ? 100.0 * double(c) / double(m) : 0.0;
  };
  char buf[64];
  auto fmt = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return std::string(buf);
  };
  if (json) {
    for (std::size_t i = 0; i <= probes.size(); ++i) {
      const bool all = i == probes.size();
      if (all && probes.size() < 2) break;
      std::cout << "{\"bench\": \"stall_probe\", \"cpu\": "
                << (all ? "\"any\"" : std::to_string(probes[i].cpu))
                << ", \"seconds\": " << fmt(double(run_ns) / 1e9)
                << ", \"period_us\": " << period_us
                << ", \"periods\": " << observed(all ? seen_by_all : probes[i].seen)
                << ", \"rt_priority\": " << priority << ", \"pause_ms\": " << pause_ms;
      if (!all) std::cout << ", \"max_gap_us\": " << fmt(double(probes[i].max_gap_ns) / 1e3);
      std::cout << ", \"thresholds\": [";
      for (std::size_t k = 0; k < th.size(); ++k) {
        std::cout << (k ? ", " : "") << "{\"gap_us\": " << thresholds_us[k]
                  << ", \"periods_percent\": "
                  << fmt(all ? share(any, seen_by_all, k)
                             : share(probes[i].hit, probes[i].seen, k));
        if (!all)
          std::cout << ", \"gaps\": " << probes[i].gaps[k]
                    << ", \"lost_ms\": " << fmt(double(probes[i].lost_ns[k]) / 1e6);
        std::cout << "}";
      }
      std::cout << "]}\n";
    }
    return 0;
  }
  std::cout << "| CPU | max gap |";
  for (int x : thresholds_us) std::cout << " gaps > " << x << " us: count, periods, lost |";
  std::cout << "\n|---|---|";
  for (std::size_t k = 0; k < th.size(); ++k) std::cout << "---|";
  std::cout << "\n";
  for (const auto& p : probes) {
    std::cout << "| " << p.cpu << " | " << fmt(double(p.max_gap_ns) / 1e3) << " us |";
    for (std::size_t k = 0; k < th.size(); ++k)
      std::cout << " " << p.gaps[k] << ", " << fmt(share(p.hit, p.seen, k)) << " %, "
                << fmt(double(p.lost_ns[k]) / 1e6) << " ms |";
    std::cout << "\n";
  }
  if (probes.size() > 1) {
    std::cout << "| any | |";
    for (std::size_t k = 0; k < th.size(); ++k)
      std::cout << " " << fmt(share(any, seen_by_all, k)) << " % |";
    std::cout << "\n";
  }
  std::cout << "(" << observed(seen_by_all) << " periods of " << period_us << " us"
            << (pause_ms > 0 ? " outside the pauses" : "")
            << "; periods: the share of them a gap longer than the threshold overlaps)\n";
  return 0;
}
