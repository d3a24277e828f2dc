#include "fjm/app/realtime.hpp"

#include <pthread.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>

namespace fjm::app::rt {

void add_options(CLI::App& app, Options& o, bool spin) {
  app.add_option("--rt-priority", o.priority,
                 "SCHED_FIFO at this priority (1-99) for the process and its DDS threads, and "
                 "mlockall; where refused: a warning and normal scheduling (default 0: off)")
      ->check(CLI::Range(0, 99));
  app.add_option_function<std::string>(
         "--cpu",
         [&o](const std::string& s) {
           try {
             o.cpus = parse_cpu_list(s);
           } catch (const std::invalid_argument& e) {
             throw CLI::ValidationError(e.what());
           }
         },
         "Pin the process (and its DDS threads) to these CPUs, e.g. 1, 0,1 or 0-1")
      ->type_name("LIST");
  if (spin)
    app.add_option("--spin-us", o.spin_us,
                   "Realtime loop: sleep to each deadline minus this many us, then spin (default 50)")
        ->check(CLI::Range(0, 10000));
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::set<int> cpus;
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("--cpu: '" + s + "' in '" + text + "' is not a CPU number");
    return std::stoi(s);
  };
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos) {
      cpus.insert(number(part));
    } else {
      const int a = number(part.substr(0, dash)), b = number(part.substr(dash + 1));
      if (b < a) throw std::invalid_argument("--cpu: range '" + part + "' runs backwards");
      for (int c = a; c <= b; ++c) cpus.insert(c);
    }
    pos = comma + 1;
  }
  if (cpus.empty() || *cpus.rbegin() >= CPU_SETSIZE)
    throw std::invalid_argument("--cpu: '" + text + "' is not a CPU list");
  return {cpus.begin(), cpus.end()};
}

namespace {

int linux_set_fifo(int priority) { return set_thread_fifo(priority); }

int linux_set_affinity(const cpu_set_t& set) {
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

int linux_lock_memory() { return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; }

// CAP_IPC_LOCK (bit 14) in the effective set, from /proc/self/status (no libcap).
bool has_cap_ipc_lock() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("CapEff:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> 14) & 1;
  return false;
}

bool linux_may_lock_all() {
  rlimit r{};
  if (getrlimit(RLIMIT_MEMLOCK, &r) == 0 && r.rlim_cur == RLIM_INFINITY) return true;
  return has_cap_ipc_lock();
}

int linux_max_cpu() { return int(sysconf(_SC_NPROCESSORS_CONF)); }

std::string cpu_text(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

}  // namespace

int set_thread_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}

const Syscalls& linux_syscalls() {
  static const Syscalls s{linux_set_fifo, linux_set_affinity, linux_lock_memory,
                          linux_may_lock_all, linux_max_cpu};
  return s;
}

Applied apply(const Options& o, const std::string& service, const Syscalls& sys) {
  Applied a;
  auto warn = [&](std::string m) {
    spdlog::warn("{}", m);
    a.warnings.push_back(std::move(m));
  };
  if (!o.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    const int n = sys.max_cpu();
    std::vector<int> unknown;
    for (int c : o.cpus) {
      if (c < n)
        CPU_SET(c, &set);
      else
        unknown.push_back(c);
    }
    if (!unknown.empty())
      warn("--cpu " + cpu_text(unknown) + ": this host has CPUs 0-" + std::to_string(n - 1) +
           " only; ignored");
    if (CPU_COUNT(&set) > 0) {
      if (const int e = sys.set_affinity(set); e != 0)
        warn("--cpu " + cpu_text(o.cpus) + " refused (" + std::strerror(e) +
             "): running on every CPU allowed");
      else
        a.pinned = true;
    }
  }
  if (o.priority > 0) {
    if (!sys.may_lock_all()) {
      warn("memory not locked: the memlock limit is finite and CAP_IPC_LOCK is missing (allow "
           "it with ulimit -l unlimited / compose ulimits memlock: -1); page faults may delay ticks");
    } else if (const int e = sys.lock_memory(); e != 0) {
      warn(std::string("mlockall refused (") + std::strerror(e) +
           "): memory not locked; page faults may delay ticks");
    } else {
      a.locked = true;
    }
    if (const int e = sys.set_fifo(o.priority); e != 0)
      warn("--rt-priority " + std::to_string(o.priority) + ": SCHED_FIFO refused (" +
           std::strerror(e) +
           "; needs CAP_SYS_NICE or an rtprio limit >= the priority): normal scheduling");
    else
      a.fifo = true;
  }
  if (a.fifo || a.pinned || a.locked)
    spdlog::info("{} realtime: {}{}{}", service,
                 a.fifo ? "SCHED_FIFO priority " + std::to_string(o.priority) : "normal scheduling",
                 a.locked ? ", memory locked" : "",
                 a.pinned ? ", CPUs " + cpu_text(o.cpus) : "");
  return a;
}

timespec add_ns(timespec t, std::int64_t ns) {
  std::int64_t total = std::int64_t(t.tv_nsec) + ns % kNsPerS;
  std::int64_t sec = std::int64_t(t.tv_sec) + ns / kNsPerS;
  if (total >= kNsPerS) {
    total -= kNsPerS;
    ++sec;
  } else if (total < 0) {
    total += kNsPerS;
    --sec;
  }
  timespec r{};
  r.tv_sec = time_t(sec);
  r.tv_nsec = long(total);
  return r;
}

std::int64_t diff_ns(const timespec& a, const timespec& b) {
  return (std::int64_t(a.tv_sec) - std::int64_t(b.tv_sec)) * kNsPerS +
         (std::int64_t(a.tv_nsec) - std::int64_t(b.tv_nsec));
}

timespec sleep_target(const timespec& deadline, std::int64_t spin_ns) {
  return add_ns(deadline, -spin_ns);
}

timespec monotonic_now() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t;
}

PeriodicTimer::PeriodicTimer(std::int64_t period_ns, std::int64_t spin_ns)
    : period_ns_(period_ns), spin_ns_(spin_ns) {
  restart();
}

void PeriodicTimer::restart() { next_ = monotonic_now(); }

void PeriodicTimer::restart_at(std::chrono::steady_clock::time_point t) {
  const std::int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  next_ = add_ns(timespec{0, 0}, ns);
}

std::int64_t PeriodicTimer::wait() {
  next_ = add_ns(next_, period_ns_);
  timespec now = monotonic_now();
  if (diff_ns(next_, now) > spin_ns_) {
    const timespec wake = sleep_target(next_, spin_ns_);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
    }
    now = monotonic_now();
  }
  while (diff_ns(next_, now) > 0) now = monotonic_now();  // the spin: at most spin_ns
  return diff_ns(now, next_);
}

PeriodicTimer periodic_thread(const Options& o, double dt) {
  if (o.priority >= 2)
    if (const int e = set_thread_fifo(o.priority - 1); e != 0 && e != EPERM)
      spdlog::warn("periodic thread: SCHED_FIFO {} refused ({})", o.priority - 1, std::strerror(e));
  return PeriodicTimer(std::llround(dt * 1e9), std::int64_t(o.spin_us) * 1000);
}

void write_histogram(const std::string& path, const nodes::LatencyHistogram& h) {
  std::ofstream f(path);
  h.write(f);
  f.flush();
  if (!f) spdlog::warn("latency histogram: cannot write {}", path);
}

}  // namespace fjm::app::rt
