// fjm-bench-pingpong: round trip of the lockstep payload over DDS between two processes, on Fast
// DDS or Cyclone DDS (--dds), or across vendors (--pong-dds: the pong on the other vendor).
//
// ping writes ControlCommand(tick) on fjm/control_command; pong answers PlantState(tick) on
// fjm/plant_state from its listener callback (as the plant should); ping times write -> answer.
// --qos services (the default): each topic's QoS from the services' table (qos_for_topic: reliable,
// keep last kLockstepDepth, volatile) and the commands' 1 s liveliness lease, as fjm-plant and
// fjm-controller create them; --qos keep-all: reliable, keep all, volatile (the QoS this benchmark
// used earlier). Without --role the binary forks
// into both roles (before any DDS entity exists); with --role ping|pong run it twice with the
// same --domain.
//
// Prints one JSON line:
// {"bench":"fastdds_pingpong","payload":"PlantState/ControlCommand","n":..,"p50_us":..,...}
// ("cyclonedds_pingpong", or "fastdds_to_cyclonedds_pingpong" across vendors: ping's vendor first).

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/pubsub_of.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/qos_table.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"
#ifdef FJM_HAVE_CYCLONEDDS
#include "fjm/cyclone/endpoints.hpp"
#include "fjm/cyclone/participant.hpp"
#endif

namespace ft = fjm::transport;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

constexpr int32_t kStopTick = -1;
const char* kRunId = "bench-pingpong";

struct Options {
  std::string role = "both";
  int domain = -1;
  int n = 20000;
  int warmup = 1000;
  std::string profile;
  std::string profile_name;
  bool udp_only = false;
  bool data_sharing = false;
  bool ping_callback = false;
  std::string dds = "fastdds";       // ping's vendor
  std::string pong_dds;              // pong's vendor (empty: --dds)
  std::string cyclone_config;        // Cyclone configuration (empty: the loopback one)
  std::string qos = "services";      // services | keep-all | keep-last-16
};

// The QoS of one of the two topics: the services' (fjm-plant, fjm-controller) or keep all.
ft::Qos topic_qos(const Options& o, const std::string& topic) {
  if (o.qos == "keep-all") return ft::qos_keep_all_reliable();
  if (o.qos == "keep-last-16") return ft::qos_keep_last_reliable(16);
  ft::Qos q = ft::qos_for_topic(topic);
  if (topic == fjm::TOPIC_CONTROL_COMMAND) q = q.with_liveliness(ft::kCommandLivelinessLease);
  return q;
}

ft::ParticipantOptions participant_options(const Options& o, const char* role) {
  ft::ParticipantOptions p;
  p.domain_id = o.domain;
  p.profile_file = o.profile;
  p.profile_name = o.profile_name;
  p.udp_only = o.udp_only;
  p.data_sharing = o.data_sharing;
  p.name = std::string("fjm_bench_") + role;
  return p;
}

// The vendors: a participant, typed writers and readers, waiting for acknowledgements.
struct FastDds {
  using Participant = ft::Participant;
  template <class T> using Writer = ft::Writer<T, typename ft::PubSubOf<T>::type>;
  template <class T> using Reader = ft::Reader<T, typename ft::PubSubOf<T>::type>;
  static Participant make(const Options& o, const char* role) {
    return Participant(participant_options(o, role));
  }
  static bool data_sharing(const Participant& p) { return p.data_sharing(); }
  template <class W>
  static void wait_for_acks(W& w) {
    w.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
};
#ifdef FJM_HAVE_CYCLONEDDS
struct CycloneDds {
  using Participant = fjm::cyclone::Participant;
  template <class T> using Writer = fjm::cyclone::Writer<T>;
  template <class T> using Reader = fjm::cyclone::Reader<T>;
  static Participant make(const Options& o, const char* role) {
    fjm::cyclone::ParticipantOptions p;
    p.domain_id = o.domain;
    p.config = o.cyclone_config.empty() ? std::string("file://" FJM_CYCLONE_CONFIG)
                                        : o.cyclone_config;
    p.name = std::string("fjm_bench_") + role;
    return Participant(p);
  }
  static bool data_sharing(const Participant&) { return false; }
  template <class W>
  static void wait_for_acks(W& w) { dds_wait_for_acks(w.raw(), DDS_SECS(2)); }
};
#endif

// Answers every command from the listener callback until the stop tick.
template <class B>
int run_pong(const Options& o) {
  using StateWriter = typename B::template Writer<fjm::PlantState>;
  using CommandReader = typename B::template Reader<fjm::ControlCommand>;
  typename B::Participant participant = B::make(o, "pong");
  StateWriter states(participant, fjm::TOPIC_PLANT_STATE, topic_qos(o, fjm::TOPIC_PLANT_STATE));

  std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;
  fjm::PlantState state;
  state.run_id(kRunId);
  CommandReader commands(participant, fjm::TOPIC_CONTROL_COMMAND, topic_qos(o, fjm::TOPIC_CONTROL_COMMAND),
                         [&](const fjm::ControlCommand& c) {
                           if (c.tick() == kStopTick) {
                             std::lock_guard<std::mutex> lock(mutex);
                             stop = true;
                             cv.notify_all();
                             return;
                           }
                           state.iteration(c.iteration());
                           state.tick(c.tick());
                           state.t(c.tick() * 1e-3);
                           state.x({c.u(), 0.0, -c.u(), 0.0});
                           state.applied_torque(c.u());
                           states.write(state);
                         });
  std::unique_lock<std::mutex> lock(mutex);
  if (!cv.wait_for(lock, 600s, [&] { return stop; })) {
    std::fprintf(stderr, "pong: no stop within 600 s, giving up\n");
    return 1;
  }
  return 0;
}

struct PingResult {
  std::vector<double> rtt_us;
  bool data_sharing = false;
  bool ok = false;
};

template <class B>
PingResult run_ping(const Options& o) {
  using CommandWriter = typename B::template Writer<fjm::ControlCommand>;
  using StateReader = typename B::template Reader<fjm::PlantState>;
  typename B::Participant participant = B::make(o, "ping");
  const int total = o.warmup + o.n;

  std::mutex mutex;
  std::condition_variable cv;
  int32_t last_tick = -1;  // highest tick answered
  constexpr int32_t kMaxHandshake = 100;
  std::vector<Clock::time_point> sent(static_cast<size_t>(kMaxHandshake + total) + 2);
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<size_t>(o.n));
  std::atomic<int32_t> first_tick{0};  // first tick after the handshake (0: handshake)
  bool done = false;

  CommandWriter commands(participant, fjm::TOPIC_CONTROL_COMMAND, topic_qos(o, fjm::TOPIC_CONTROL_COMMAND));
  fjm::ControlCommand command;
  command.run_id(kRunId);
  command.iteration(1);

  auto send = [&](int32_t tick) {
    command.tick(tick);
    command.u(0.001 * tick);
    sent[static_cast<size_t>(tick)] = Clock::now();
    return commands.write(command);
  };

  StateReader states(participant, fjm::TOPIC_PLANT_STATE, topic_qos(o, fjm::TOPIC_PLANT_STATE), [&](const fjm::PlantState& s) {
    const auto now = Clock::now();
    const int32_t tick = s.tick();
    const int32_t first = first_tick.load();
    if (o.ping_callback && first > 0 && tick >= first) {
      // Chained: time and send the next command from the callback (no thread wake-up).
      if (tick >= first + o.warmup) {
        rtt_us.push_back(std::chrono::duration<double, std::micro>(now - sent[tick]).count());
      }
      if (tick - first + 1 < total) {
        send(tick + 1);
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
      last_tick = tick;
      cv.notify_all();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      last_tick = std::max(last_tick, tick);
    }
    cv.notify_all();
  });

  PingResult result;
  result.data_sharing = B::data_sharing(participant);
  if (!commands.wait_for_matched(20s) || !states.wait_for_matched(20s)) {
    std::fprintf(stderr, "ping: pong not matched within 20 s (same --domain?)\n");
    return result;
  }
  // Handshake: volatile samples reach only readers the writer knows already, so resend until
  // the first answer proves that both directions are matched on both sides.
  int32_t tick = 0;
  for (;;) {
    ++tick;
    send(tick);
    std::unique_lock<std::mutex> lock(mutex);
    if (cv.wait_for(lock, 200ms, [&] { return last_tick >= 1; })) break;
    if (tick >= kMaxHandshake) {
      std::fprintf(stderr, "ping: no answer to the handshake\n");
      return result;
    }
  }
  {
    // Let stray handshake answers arrive before timing.
    std::this_thread::sleep_for(50ms);
    std::lock_guard<std::mutex> lock(mutex);
    first_tick = tick + 1;
  }

  if (o.ping_callback) {
    send(first_tick.load());
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, 600s, [&] { return done; })) {
      std::fprintf(stderr, "ping: chained run did not finish\n");
      return result;
    }
  } else {
    for (int i = 0; i < total; ++i) {
      const int32_t t = first_tick + i;
      if (!send(t)) {
        std::fprintf(stderr, "ping: write refused at tick %d\n", t);
        return result;
      }
      std::unique_lock<std::mutex> lock(mutex);
      if (!cv.wait_for(lock, 5s, [&] { return last_tick >= t; })) {
        std::fprintf(stderr, "ping: no answer to tick %d within 5 s\n", t);
        return result;
      }
      const auto now = Clock::now();
      if (i >= o.warmup) {
        rtt_us.push_back(std::chrono::duration<double, std::micro>(now - sent[t]).count());
      }
    }
  }
  command.tick(kStopTick);
  commands.write(command);
  B::wait_for_acks(commands);
  result.rtt_us = std::move(rtt_us);
  result.ok = true;
  return result;
}

double percentile(const std::vector<double>& sorted, double p) {
  const auto i = static_cast<size_t>(p * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(i, sorted.size() - 1)];
}

void print_json(const Options& o, bool data_sharing, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  // udp_only (forced), else the participant profile used, else Fast DDS builtin (SHM + UDPv4).
  // (Cyclone DDS: its configuration, the shipped loopback one by default.)
  const std::string transport = o.udp_only                 ? "udp_only"
                                : !o.profile_name.empty()  ? o.profile_name
                                : !o.profile.empty()       ? "xml_default_profile"
                                                           : "builtin";
  const std::string pong = o.pong_dds.empty() ? o.dds : o.pong_dds;
  const std::string bench = pong == o.dds ? o.dds : o.dds + "_to_" + pong;
  std::printf(
      "{\"bench\":\"%s_pingpong\",\"payload\":\"PlantState/ControlCommand\",\"n\":%zu,"
      "\"p50_us\":%.1f,\"p90_us\":%.1f,\"p99_us\":%.1f,\"mean_us\":%.1f,\"max_us\":%.1f,"
      "\"transport\":\"%s\",\"data_sharing\":%s,\"ping_side\":\"%s\",\"qos\":\"%s\",\"domain\":%d}\n",
      bench.c_str(), v.size(), percentile(v, 0.50), percentile(v, 0.90), percentile(v, 0.99),
      sum / static_cast<double>(v.size()), v.back(), transport.c_str(),
      data_sharing ? "true" : "false", o.ping_callback ? "callback" : "thread", o.qos.c_str(), o.domain);
  std::fflush(stdout);
}

template <class B>
int run_ping_and_print(const Options& o) {
  PingResult r = run_ping<B>(o);
  if (!r.ok || r.rtt_us.empty()) return 1;
  print_json(o, r.data_sharing, std::move(r.rtt_us));
  return 0;
}

// The role on its vendor.
int run_role(const Options& o, const std::string& role) {
  const std::string& dds = role == "pong" && !o.pong_dds.empty() ? o.pong_dds : o.dds;
  if (dds == "fastdds") return role == "pong" ? run_pong<FastDds>(o) : run_ping_and_print<FastDds>(o);
#ifdef FJM_HAVE_CYCLONEDDS
  return role == "pong" ? run_pong<CycloneDds>(o) : run_ping_and_print<CycloneDds>(o);
#else
  std::fprintf(stderr, "this build has no Cyclone DDS backend\n");
  return 2;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"DDS ping-pong round trip of the lockstep payload (Fast DDS, Cyclone DDS or across)"};
  app.add_option("--dds", o.dds, "ping's vendor: fastdds (default) or cyclonedds")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--pong-dds", o.pong_dds, "pong's vendor (default: --dds)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--cyclone-config", o.cyclone_config,
                 "Cyclone DDS configuration, as CYCLONEDDS_URI (default: "
                 "file://.../deploy/cyclonedds_loopback.xml)");
  app.add_option("--role", o.role, "both (fork), ping or pong")
      ->check(CLI::IsMember({"both", "ping", "pong"}));
  app.add_option("--domain", o.domain,
                 "DDS domain id (default: $FJM_DOMAIN, else random 200..232 with --role both)")
      ->check(CLI::Range(0, 232));
  app.add_option("--n", o.n, "timed round trips")->check(CLI::PositiveNumber);
  app.add_option("--warmup", o.warmup, "untimed round trips first")->check(CLI::NonNegativeNumber);
  app.add_option("--profile", o.profile, "Fast DDS XML profiles file (the Fast DDS side)")->check(CLI::ExistingFile);
  app.add_option("--profile-name", o.profile_name, "participant profile (default: the default one)");
  app.add_flag("--udp-only", o.udp_only, "UDPv4 transport only (no shared memory, no data-sharing)");
  app.add_flag("--data-sharing", o.data_sharing,
               "turn Fast DDS data-sharing on (off by default, as in the services)");
  app.add_flag("--ping-callback", o.ping_callback,
               "ping sends the next command from its listener callback (no thread wake-up)");
  app.add_option("--qos", o.qos,
                 "services: the services' QoS of the two topics (keep last, the commands' liveliness "
                 "lease; default); keep-all: reliable keep all; keep-last-16: reliable keep last 16")
      ->check(CLI::IsMember({"services", "keep-all", "keep-last-16"}));
  CLI11_PARSE(app, argc, argv);

  try {
    if (o.domain < 0) o.domain = ft::domain_from_env_or(-1);
    if (o.domain < 0) {
      if (o.role != "both") {
        std::fprintf(stderr, "--role %s needs --domain (or FJM_DOMAIN)\n", o.role.c_str());
        return 2;
      }
      o.domain = 200 + static_cast<int>(std::random_device{}() % 33);
    }
    if (o.role != "both") return run_role(o, o.role);

    // Fork before any DDS entity (and thread) exists.
    const pid_t child = fork();
    if (child < 0) {
      std::perror("fork");
      return 1;
    }
    if (child == 0) _exit(run_role(o, "pong"));
    const int rc = run_role(o, "ping");
    for (int i = 0; i < 100; ++i) {  // up to 5 s for the pong to see the stop tick
      int status = 0;
      if (waitpid(child, &status, WNOHANG) == child) {
        return rc != 0 ? rc : (WIFEXITED(status) ? WEXITSTATUS(status) : 1);
      }
      std::this_thread::sleep_for(50ms);
    }
    kill(child, SIGTERM);
    waitpid(child, nullptr, 0);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fjm-bench-pingpong: %s\n", e.what());
    return 1;
  }
}
