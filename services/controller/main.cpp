// fjm-controller: the learning controller as a DDS service. The logic (resume handshake, lockstep
// trials, the commit gate) is fjm::nodes::ControllerNode; this file parses the flags and wires the
// node to DDS, either vendor (fjm/app/backend.hpp): listeners call it under one mutex, a 20 ms timer loop
// (woken at once when the node has pending work) drives it, and its exit code ends the program.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <thread>

#include "fjm/app/app.hpp"
#include "fjm/app/realtime.hpp"
#include "fjm/cli/cli.hpp"
#include "fjm/app/backend.hpp"
#include "fjm/nodes/controller_node.hpp"
#include "fjm/core/report.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "fjm.h"

using namespace std::chrono;
using fjm::nodes::ControllerNode;
using fjm::transport::qos_for_topic;
template <class T> using Out = fjm::app::Outbox<T>;
template <class T> using In = fjm::app::Inbox<T>;

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-controller: the error-tracking adaptive ILC as a DDS service. Runs the scenario's\n"
      "iterations against fjm-plant, stores each in fjm-memory, resumes a known run id."};
  fjm::app::CommonOptions common;
  fjm::nodes::ControllerConfig cfg;
  std::string scenario_path;
  bool json = false;
  int memory_ms = 10000, plant_ms = 2000, commit_ms = 5000, stall_ms = 3000;
  fjm::app::rt::Options rt;
  app.add_option("--scenario", scenario_path, "Scenario YAML file")->required();
  fjm::app::add_common_options(app, common);
  app.add_option("--iterations", cfg.iterations, "Override timing.iterations")->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "Per-iteration JSON lines on stdout (as fjm-sim --json)");
  app.add_flag("--new-run", cfg.new_run,
               "Start this run id afresh even if the memory knows it (the old history is archived)");
  app.add_option("--trace-every", cfg.trace_every,
                 "Publish the tracking error every N ticks (default 10)")->check(CLI::PositiveNumber);
  app.add_option("--memory-timeout", memory_ms,
                 "Give up when no learning memory answers within this many ms (default 10000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--plant-timeout", plant_ms,
                 "Restart the iteration when no plant state arrives for this many ms (default 2000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--commit-timeout", commit_ms,
                 "Send an iteration to the memory again after this many ms without a commit (default 5000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--handshake-stall", stall_ms,
                 "Secured: a DDS-Security handshake with a peer of this identity CA still pending "
                 "after this many ms, while the memory or the plant is not found, makes a new DDS "
                 "participant (each time waiting twice as long, up to 60 s; the run resumes from "
                 "the memory). Fast DDS 2.9.1 can leave a handshake hanging for good (default "
                 "3000; 0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-angle", cfg.max_angle,
                 "Refuse plant states with |q1| or |q2| above this many rad: the trial is aborted "
                 "and the iteration started again, the state never stored (default 100)");
  app.add_option("--max-velocity", cfg.max_velocity,
                 "Refuse plant states with |q1'| or |q2'| above this many rad/s, as --max-angle "
                 "(default 10000)");
  fjm::app::rt::add_options(app, rt);
  fjm::add_exit_code_footer(app);
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;
  fjm::app::setup_logging("fjm-controller", common.log_level);
  fjm::app::install_signal_handlers();
  return fjm::guarded_main("fjm-controller", [&]() -> int {
    const fjm::Scenario sc = fjm::app::load_scenario(scenario_path);
    for (const auto& [flag, v] : {std::pair<const char*, double>{"--max-angle", cfg.max_angle},
                                  {"--max-velocity", cfg.max_velocity}})
      if (!(std::isfinite(v) && v > 0))
        throw fjm::ExitError(fjm::kExitUsage, std::string(flag) + " must be a finite number > 0");
    cfg.run_id = common.run_id;
    cfg.memory_timeout = milliseconds(memory_ms);
    cfg.plant_timeout = milliseconds(plant_ms);
    cfg.commit_timeout = milliseconds(commit_ms);
    cfg.handshake_stall = milliseconds(stall_ms);
    cfg.seed = (std::uint64_t(std::random_device{}()) << 32) ^ std::random_device{}();
    fjm::app::rt::apply(rt, "fjm-controller");  // before the participant: its threads inherit it
    // Each pass: one DDS participant and one node. A handshake that hung
    // (ControllerNode::wants_new_participant) ends the pass; the next one resumes the run from
    // the memory, as a restarted controller would.
    bool header = false;
    for (;;) {
      auto part = fjm::app::make_backend(common, "fjm-controller");
      cfg.domain_id = part.domain_id();
      Out<fjm::TrialCommand> trial(part, fjm::TOPIC_TRIAL_COMMAND);
      Out<fjm::ControlCommand> cmd(
          part, fjm::TOPIC_CONTROL_COMMAND, qos_for_topic(fjm::TOPIC_CONTROL_COMMAND).with_liveliness(fjm::transport::kCommandLivelinessLease));
      Out<fjm::TrackingError> track(part, fjm::TOPIC_TRACKING_ERROR);
      // The commit (summary + chunks) is written outside the node's mutex (fjm/app/backend.hpp).
      fjm::app::DeferredOutbox<fjm::IterationSummary> summary(part, fjm::TOPIC_ITERATION_SUMMARY);
      fjm::app::DeferredOutbox<fjm::LearningChunk> chunks(part, fjm::TOPIC_LEARNING_CHUNK);
      Out<fjm::ResumeRequest> req(part, fjm::TOPIC_RESUME_REQUEST);
      fjm::app::NodeDriver<ControllerNode> drv({&summary, &chunks});
      In<fjm::PlantState> state(
          part, fjm::TOPIC_PLANT_STATE, drv.to<fjm::PlantState>(&ControllerNode::on_state));
      In<fjm::LearningCommitted> committed(
          part, fjm::TOPIC_LEARNING_COMMITTED, drv.to<fjm::LearningCommitted>(&ControllerNode::on_committed));
      In<fjm::ResumeReply> reply(
          part, fjm::TOPIC_RESUME_REPLY, drv.to<fjm::ResumeReply>(&ControllerNode::on_reply));
      In<fjm::LearningChunk> restore(
          part, fjm::TOPIC_LEARNING_RESTORE, drv.to<fjm::LearningChunk>(&ControllerNode::on_restore));
      const fjm::app::BackendHandshakes handshakes(part);  // before the node: it points at it
      ControllerNode node(sc, cfg, {trial, cmd, track, summary, chunks, req, state, committed, reply, restore});
      node.watch_handshakes(handshakes);
      const auto attached = drv.attach(node);
      drv.call([](ControllerNode& n, fjm::nodes::TimePoint now) { n.start(now); });
      // A changed CRL (make-pki.sh --revoke / --rotate): a new participant loads it, and peers it
      // now revokes (a removed viewer) lose this controller's data; not while a commit is under
      // way (the next pass resumes from the memory, as a restarted controller would).
      bool reload_crl = false;
      drv.run(milliseconds(20),
              [&reload_crl](ControllerNode& n) {
                if (fjm::app::stop_requested()) n.interrupt(fjm::nodes::Clock::now());
                using P = ControllerNode::Phase;
                reload_crl = !n.finished() && fjm::app::crl_changed() && n.phase() != P::CommitPending &&
                             n.phase() != P::Committing && n.phase() != P::Resending;
                return n.finished() || reload_crl;
              },
              [&](ControllerNode& n) {
                if (!header && n.resumed()) {
                  if (!json && n.first() < n.last()) std::cout << fjm::table_header(sc.plant.measurement.has_value()) << "\n" << std::flush;
                  header = true;
                }
                for (const auto& f : n.take_results())
                  std::cout << (json ? fjm::figures_to_json(f) : fjm::table_row(f)) << "\n" << std::flush;
              });
      if (node.wants_new_participant() || reload_crl) {
        if (node.resumed()) cfg.new_run = false;  // the run exists now: never archive it again
        if (reload_crl) {
          spdlog::info("security: a new participant, to load the changed certificate revocation list");
          // a request of its own: the memory answers a request id it has seen with its first reply
          cfg.seed = (std::uint64_t(std::random_device{}()) << 32) ^ std::random_device{}();
        } else
          cfg.handshake_stall = std::min(2 * cfg.handshake_stall, milliseconds(60000));
        continue;
      }
      if (fjm::app::security_expired()) return fjm::kExitSecurity;  // its identity expired (logged)
      if (node.exit_code() != fjm::kExitOk) throw fjm::ExitError(node.exit_code(), node.message());
      // Give reliable writers a moment to deliver the stop and the last summary.
      std::this_thread::sleep_for(milliseconds(100));
      return fjm::kExitOk;
    }
  }, [](const std::string& m) { spdlog::error("{}", m); });
}
