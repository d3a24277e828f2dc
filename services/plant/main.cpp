// fjm-plant: the simulated flexible-joint manipulator as a DDS service. The logic (lockstep
// trials, attempt ids, the command watchdog, the realtime zero-order hold) is
// fjm::nodes::PlantNode; this file parses the flags and wires the node to DDS, either vendor
// (fjm/app/backend.hpp): listeners call it under one mutex, and a 20 ms timer loop (lockstep) or a
// periodic loop at dt (--realtime; --rt-priority, --cpu: fjm/app/realtime.hpp) drives it.
#include <spdlog/spdlog.h>

#include "fjm/app/app.hpp"
#include "fjm/app/realtime.hpp"
#include "fjm/cli/cli.hpp"
#include "fjm/app/backend.hpp"
#include "fjm/nodes/plant_node.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm.h"

using namespace std::chrono;
using fjm::nodes::PlantNode;
using fjm::nodes::TimePoint;
using fjm::transport::qos_for_topic;

namespace {

// --realtime: one on_period per dt on an absolute CLOCK_MONOTONIC grid (sleep, then a short
// spin: fjm/app/realtime.hpp); the grid restarts while no trial runs, and is anchored at each
// trial's start (the START arrives in the command listener, which writes state(0) at once): the
// first period is due one dt after state(0), not at the idle grid's next point, which could come
// before command(0) could arrive or, when the period thread was held up, lie in the past and make
// the first periods run back to back, each one late.
void realtime_loop(fjm::app::NodeDriver<PlantNode>& drv, double dt, const fjm::app::rt::Options& rt) {
  fjm::app::rt::PeriodicTimer timer = fjm::app::rt::periodic_thread(rt, dt);
  TimePoint anchored{};  // the trial start the grid is anchored at
  while (!fjm::app::stop_requested()) {
    timer.wait();
    bool active = true, new_trial = false;
    TimePoint start{};
    drv.call([&](PlantNode& n, TimePoint now) {
      start = n.trial_start();
      new_trial = n.active() && start != anchored;
      if (!new_trial) active = n.on_period(now, timer.due());
    });
    if (new_trial) {
      timer.restart_at(start);  // period 0 at start + dt
      anchored = start;
    } else if (!active) {
      timer.restart();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjm-plant: the simulated flexible-joint manipulator as a DDS service (lockstep by default)."};
  fjm::app::CommonOptions o;
  fjm::nodes::PlantConfig cfg;
  std::string scenario_path;
  int timeout_ms = 500;
  fjm::app::rt::Options rt;
  std::string latency_out;
  app.add_option("--scenario", scenario_path, "Scenario YAML file (plant section)")->required();
  fjm::app::add_common_options(app, o);
  app.add_option("--command-timeout", timeout_ms,
                 "Abort the trial when no command arrives within this many ms (default 500)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--realtime", cfg.realtime,
               "Run on a wall-clock timer at dt, holding the latest command, and count late commands");
  fjm::app::rt::add_options(app, rt, /*spin=*/true);
  app.add_option("--latency-histogram", latency_out,
                 "Realtime: at exit, write the command latency histogram to FILE ('us count' lines)");
  fjm::add_exit_code_footer(app);
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  fjm::app::setup_logging("fjm-plant", o.log_level);
  fjm::app::install_signal_handlers();
  return fjm::guarded_main("fjm-plant", [&]() -> int {
    const fjm::Scenario sc = fjm::app::load_scenario(scenario_path);
    cfg.run_id = o.run_id;
    cfg.command_timeout = milliseconds(timeout_ms);
    fjm::app::rt::apply(rt, "fjm-plant");  // before the participant: its threads inherit it
    auto part = fjm::app::make_backend(o, "fjm-plant");
    fjm::app::Outbox<fjm::PlantState> state(
        part, fjm::TOPIC_PLANT_STATE, qos_for_topic(fjm::TOPIC_PLANT_STATE));
    fjm::app::NodeDriver<PlantNode> drv;
    fjm::app::Inbox<fjm::TrialCommand> trial(
        part, fjm::TOPIC_TRIAL_COMMAND, qos_for_topic(fjm::TOPIC_TRIAL_COMMAND),
        drv.to<fjm::TrialCommand>(&PlantNode::on_trial));
    fjm::app::Inbox<fjm::ControlCommand> cmd(
        part, fjm::TOPIC_CONTROL_COMMAND,
        qos_for_topic(fjm::TOPIC_CONTROL_COMMAND).with_liveliness(fjm::transport::kCommandLivelinessLease),
        drv.to<fjm::ControlCommand>(&PlantNode::on_command),
        {{}, [&](const fjm::app::LivelinessStatus& st) {
           // Only when no live command writer is left: a dead controller's writer that is
           // dropped at its lease's end (or a second controller) must not abort the trial of
           // the controller that is alive.
           if ((st.not_alive_count_change > 0 || st.alive_count_change < 0) && st.alive_count == 0)
             drv.call([](PlantNode& n, TimePoint now) { n.on_controller_lost(now); });
         }});
    PlantNode node(sc, cfg, state);
    const auto attached = drv.attach(node);
    drv.call([](PlantNode& n, TimePoint now) { n.start(now); });
    if (cfg.realtime)
      realtime_loop(drv, sc.timing.dt, rt);
    else
      drv.run(milliseconds(20), [](PlantNode&) { return fjm::app::stop_requested(); });
    drv.call([&](PlantNode& n, TimePoint) {
      n.stop();
      if (!latency_out.empty()) fjm::app::rt::write_histogram(latency_out, n.latency_total());
    });
    return fjm::app::exit_code(fjm::kExitOk);  // 12 when its identity expired while running
  }, [](const std::string& m) { spdlog::error("{}", m); });
}
