// fjm-plant: the simulated flexible-joint manipulator as a DDS service.
//
// Lockstep (default): on start(k) it resets to the initial state of iteration k (plus the seeded
// drift), publishes state(0), and advances one RK4 tick per command(i) it receives, publishing
// state(i+1), until state(n). It never advances without the command of the current tick. It
// aborts the trial when no command arrives within --command-timeout or the controller's command
// writer loses liveliness, and then waits for a new start.
// --realtime: a wall-clock timer at dt advances the plant with the latest command held
// (zero-order hold) and counts the commands that were late.
#include <spdlog/spdlog.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "fjm/app.hpp"
#include "fjm/plant.hpp"
#include "fjm/protocol.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"
#include "fjmPubSubTypes.h"

namespace {

using namespace std::chrono;
using fjm::transport::qos_for_topic;

struct Counters {
  std::atomic<long> foreign_run{0}, stale{0}, out_of_order{0}, non_finite{0}, timeouts{0},
      liveliness_aborts{0};
};

class PlantService {
 public:
  PlantService(const fjm::Scenario& sc, const fjm::app::CommonOptions& o, milliseconds timeout,
               bool realtime)
      : sc_(sc),
        run_id_(o.run_id),
        timeout_(timeout),
        realtime_(realtime),
        n_(sc.timing.ticks()),
        dt_(sc.timing.dt),
        plant_(sc.plant, sc.timing.dt),
        part_(fjm::app::make_participant(o, "fjm-plant")),
        state_w_(part_, fjm::TOPIC_PLANT_STATE, qos_for_topic(fjm::TOPIC_PLANT_STATE)),
        trial_r_(part_, fjm::TOPIC_TRIAL_COMMAND, qos_for_topic(fjm::TOPIC_TRIAL_COMMAND),
                 [this](const fjm::TrialCommand& c) { on_trial(c); }),
        cmd_r_(part_, fjm::TOPIC_CONTROL_COMMAND,
               qos_for_topic(fjm::TOPIC_CONTROL_COMMAND).with_liveliness(milliseconds(1000)),
               [this](const fjm::ControlCommand& c) { on_command(c); },
               {{}, [this](const auto& st) { on_liveliness(st); }}) {}

  void run() {
    spdlog::info("plant ready: run '{}', {} ticks of {} s per trial, {} mode, command timeout {} ms",
                 run_id_, n_, dt_, realtime_ ? "realtime" : "lockstep", timeout_.count());
    if (realtime_) {
      realtime_loop();
    } else {
      while (!fjm::app::stop_requested()) {
        std::this_thread::sleep_for(milliseconds(20));
        watchdog();
      }
    }
    report_counters();
  }

 private:
  // --- lockstep -------------------------------------------------------------------------------
  void on_trial(const fjm::TrialCommand& c) {
    if (fjm::protocol::str(c.run_id()) != run_id_) {
      ++cnt_.foreign_run;
      return;
    }
    std::lock_guard<std::mutex> lk(m_);
    if (c.command() == fjm::TRIAL_START) {
      if (active_)
        spdlog::warn("start of iteration {} while iteration {} was at tick {}: previous trial dropped",
                     c.iteration(), k_, tick_);
      if (c.n_ticks() != n_ || std::fabs(c.dt() - dt_) > 1e-15) {
        spdlog::error("start of iteration {} asks for {} ticks of {} s; this plant's scenario has {} of {} s: ignored",
                      c.iteration(), c.n_ticks(), c.dt(), n_, dt_);
        return;
      }
      k_ = c.iteration();
      attempt_ = c.attempt();
      tick_ = 0;
      late_ = 0;
      held_u_ = 0.0;
      cmd_tick_ = -1;
      plant_.reset(fjm::initial_state_for_iteration(sc_.plant, k_));
      active_ = true;
      t_start_ = last_cmd_time_ = steady_clock::now();
      spdlog::info("iteration {} started (attempt {:08x})", k_, attempt_);
      publish_locked(0.0);
    } else {
      if (active_)
        spdlog::info("iteration {} {} by the controller at tick {}", k_,
                     c.command() == fjm::TRIAL_ABORT ? "aborted" : "stopped", tick_);
      else if (c.command() == fjm::TRIAL_STOP)
        spdlog::info("run '{}' finished (stop from the controller)", run_id_);
      active_ = false;
    }
  }

  void on_command(const fjm::ControlCommand& c) {
    if (fjm::protocol::str(c.run_id()) != run_id_) {
      ++cnt_.foreign_run;
      return;
    }
    if (!fjm::protocol::all_finite(c)) {
      ++cnt_.non_finite;
      spdlog::error("command for tick {} of iteration {} has a non-finite u: rejected", c.tick(),
                    c.iteration());
      return;
    }
    std::lock_guard<std::mutex> lk(m_);
    if (!active_ || c.iteration() != k_ || c.attempt() != attempt_) {
      ++cnt_.stale;
      return;
    }
    if (realtime_) {
      if (c.tick() > cmd_tick_) {
        cmd_tick_ = c.tick();
        held_u_ = c.u();
        last_cmd_time_ = steady_clock::now();
      } else {
        ++cnt_.out_of_order;
      }
      return;
    }
    if (c.tick() != tick_) {
      ++cnt_.out_of_order;
      return;
    }
    const double applied = plant_.step(c.u());
    ++tick_;
    publish_locked(applied);
    if (tick_ == n_) finish_locked();
  }

  void on_liveliness(const eprosima::fastdds::dds::LivelinessChangedStatus& st) {
    if (st.not_alive_count_change > 0 || st.alive_count_change < 0) {
      std::lock_guard<std::mutex> lk(m_);
      if (active_) {
        ++cnt_.liveliness_aborts;
        spdlog::warn("controller's command writer lost liveliness: iteration {} aborted at tick {}",
                     k_, tick_);
        active_ = false;
      }
    }
  }

  void watchdog() {
    std::lock_guard<std::mutex> lk(m_);
    if (active_ && steady_clock::now() - last_publish_ > timeout_) {
      ++cnt_.timeouts;
      spdlog::warn("no command for tick {} of iteration {} within {} ms: trial aborted, waiting for a new start",
                   tick_, k_, timeout_.count());
      active_ = false;
    }
  }

  void publish_locked(double applied) {
    fjm::PlantState s;
    s.run_id(run_id_);
    s.iteration(k_);
    s.attempt(attempt_);
    s.tick(tick_);
    s.t(tick_ * dt_);
    const auto& x = plant_.state();
    s.x({x[0], x[1], x[2], x[3]});
    s.applied_torque(applied);
    last_publish_ = steady_clock::now();
    if (!state_w_.write(s)) spdlog::error("state of tick {} could not be written", tick_);
  }

  void finish_locked() {
    active_ = false;
    const double wall = duration<double>(steady_clock::now() - t_start_).count();
    if (realtime_)
      spdlog::info("iteration {} done: {} ticks in {:.3f} s, {} late commands ({:.2f}%)", k_,
                   n_ + 1, wall, late_, 100.0 * double(late_) / double(n_));
    else
      spdlog::info("iteration {} done: {} ticks in {:.3f} s", k_, n_ + 1, wall);
  }

  // --- realtime -------------------------------------------------------------------------------
  void realtime_loop() {
    timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    const long period_ns = std::lround(dt_ * 1e9);
    while (!fjm::app::stop_requested()) {
      next.tv_nsec += period_ns;
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      std::lock_guard<std::mutex> lk(m_);
      if (!active_) {
        clock_gettime(CLOCK_MONOTONIC, &next);
        continue;
      }
      if (cmd_tick_ != tick_) ++late_;  // the command of this tick has not arrived: hold the last
      if (steady_clock::now() - last_cmd_time_ > timeout_) {
        ++cnt_.timeouts;
        spdlog::warn("no command within {} ms (realtime, tick {} of iteration {}): trial aborted",
                     timeout_.count(), tick_, k_);
        active_ = false;
        continue;
      }
      const double applied = plant_.step(held_u_);
      ++tick_;
      publish_locked(applied);
      if (tick_ == n_) finish_locked();
    }
  }
  void report_counters() {
    spdlog::info("plant stops; ignored samples: {} of other runs, {} stale, {} out of order, "
                 "{} non-finite; {} trials aborted by timeout, {} by lost liveliness",
                 cnt_.foreign_run.load(), cnt_.stale.load(), cnt_.out_of_order.load(),
                 cnt_.non_finite.load(), cnt_.timeouts.load(), cnt_.liveliness_aborts.load());
  }

  fjm::Scenario sc_;
  std::string run_id_;
  milliseconds timeout_;
  bool realtime_;
  int n_;
  double dt_;
  fjm::PlantSimulator plant_;
  std::mutex m_;
  bool active_ = false;
  int k_ = -1;
  std::uint32_t attempt_ = 0;
  int tick_ = 0;
  long late_ = 0;
  double held_u_ = 0;
  int cmd_tick_ = -1;
  steady_clock::time_point t_start_{}, last_publish_{}, last_cmd_time_{};
  Counters cnt_;
  fjm::transport::Participant part_;
  fjm::transport::Writer<fjm::PlantState, fjm::PlantStatePubSubType> state_w_;
  fjm::transport::Reader<fjm::TrialCommand, fjm::TrialCommandPubSubType> trial_r_;
  fjm::transport::Reader<fjm::ControlCommand, fjm::ControlCommandPubSubType> cmd_r_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjm-plant: the simulated flexible-joint manipulator as a DDS service (lockstep by default)."};
  fjm::app::CommonOptions o;
  std::string scenario_path;
  int timeout_ms = 500;
  bool realtime = false;
  app.add_option("--scenario", scenario_path, "Scenario YAML file (plant section)")->required();
  fjm::app::add_common_options(app, o);
  app.add_option("--command-timeout", timeout_ms,
                 "Abort the trial when no command arrives within this many ms (default 500)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--realtime", realtime,
               "Run on a wall-clock timer at dt, holding the latest command, and count late commands");
  CLI11_PARSE(app, argc, argv);
  fjm::app::setup_logging("fjm-plant", o.log_level);
  fjm::app::install_signal_handlers();
  try {
    const fjm::Scenario sc = fjm::load_scenario_file(scenario_path);
    PlantService svc(sc, o, milliseconds(timeout_ms), realtime);
    svc.run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return 0;
}
