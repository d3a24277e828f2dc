// fjm-controller: the learning controller as a DDS service.
//
// At start it asks the learning memory for the newest committed iteration of its run (and its
// theta/delta trajectories). Then, per iteration k: start(k) to the plant, one command per plant
// state, answered from the state reader's listener (the low-latency path); after the last tick
// (or an M1 abort) the iteration summary, the learning samples in chunks to the memory, and the
// next iteration only after the memory reports "committed" with the same checksum.
// The numbers come from fjm::Controller, the object fjm-sim drives in process.
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "fjm/app.hpp"
#include "fjm/controller.hpp"
#include "fjm/plant.hpp"
#include "fjm/protocol.hpp"
#include "fjm/report.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"
#include "fjmPubSubTypes.h"

namespace {

using namespace std::chrono;
using fjm::transport::qos_for_topic;
namespace proto = fjm::protocol;

// Exit codes.
constexpr int kExitRefused = 3;      // the memory refused the run (scenario mismatch, ...)
constexpr int kExitNoMemory = 4;     // no learning memory reachable
constexpr int kExitMemoryError = 5;  // the memory failed to commit
constexpr int kExitInterrupted = 130;

struct Options {
  fjm::app::CommonOptions common;
  std::string scenario_path;
  int iterations = 0;
  bool json = false;
  bool new_run = false;
  int trace_every = 10;
  int memory_timeout_ms = 10000;
  int plant_timeout_ms = 2000;
  int commit_timeout_ms = 5000;
};

class Failure : public std::runtime_error {
 public:
  Failure(int code, const std::string& m) : std::runtime_error(m), code(code) {}
  int code;
};

class ControllerService {
 public:
  ControllerService(const fjm::Scenario& sc, const Options& o)
      : sc_(sc),
        o_(o),
        run_id_(o.common.run_id),
        n_(sc.timing.ticks()),
        ctrl_(sc),
        part_(fjm::app::make_participant(o.common, "fjm-controller")),
        trial_w_(part_, fjm::TOPIC_TRIAL_COMMAND, qos_for_topic(fjm::TOPIC_TRIAL_COMMAND)),
        cmd_w_(part_, fjm::TOPIC_CONTROL_COMMAND,
               qos_for_topic(fjm::TOPIC_CONTROL_COMMAND).with_liveliness(milliseconds(1000))),
        track_w_(part_, fjm::TOPIC_TRACKING_ERROR, qos_for_topic(fjm::TOPIC_TRACKING_ERROR)),
        summary_w_(part_, fjm::TOPIC_ITERATION_SUMMARY, qos_for_topic(fjm::TOPIC_ITERATION_SUMMARY)),
        chunk_w_(part_, fjm::TOPIC_LEARNING_CHUNK, qos_for_topic(fjm::TOPIC_LEARNING_CHUNK)),
        req_w_(part_, fjm::TOPIC_RESUME_REQUEST, qos_for_topic(fjm::TOPIC_RESUME_REQUEST)),
        state_r_(part_, fjm::TOPIC_PLANT_STATE, qos_for_topic(fjm::TOPIC_PLANT_STATE),
                 [this](const fjm::PlantState& s) { on_state(s); }),
        committed_r_(part_, fjm::TOPIC_LEARNING_COMMITTED, qos_for_topic(fjm::TOPIC_LEARNING_COMMITTED),
                     [this](const fjm::LearningCommitted& c) { on_committed(c); }),
        reply_r_(part_, fjm::TOPIC_RESUME_REPLY, qos_for_topic(fjm::TOPIC_RESUME_REPLY),
                 [this](const fjm::ResumeReply& r) { on_reply(r); }),
        restore_r_(part_, fjm::TOPIC_LEARNING_RESTORE, qos_for_topic(fjm::TOPIC_LEARNING_RESTORE),
                   [this](const fjm::LearningChunk& c) { on_restore(c); }) {
    std::random_device rd;
    rng_.seed((std::uint64_t(rd()) << 32) ^ rd());
  }

  int run() {
    const int first = resume();
    const int last = o_.iterations > 0 ? o_.iterations : sc_.timing.iterations;
    if (!o_.json && first < last) std::cout << fjm::table_header() << "\n" << std::flush;
    for (int k = first; k < last; ++k) {
      const double wall = run_iteration(k);
      commit(k, wall);
      const auto& f = ctrl_.figures();
      std::cout << (o_.json ? fjm::figures_to_json(f) : fjm::table_row(f)) << "\n" << std::flush;
    }
    send_trial(fjm::TRIAL_STOP, last, 0);
    spdlog::info("run '{}' complete: iterations {}..{} ({} in this process); ignored plant states: "
                 "{} of other runs, {} stale, {} out of order, {} non-finite; {} restarted trials",
                 run_id_, 0, last - 1, last - first, foreign_, stale_, out_of_order_, non_finite_,
                 restarts_);
    // Give reliable writers a moment to deliver the stop and the last summary.
    std::this_thread::sleep_for(milliseconds(100));
    return 0;
  }

 private:
  // --- resume handshake -----------------------------------------------------------------------
  int resume() {
    const auto t0 = steady_clock::now();
    spdlog::info("run '{}': looking for the learning memory (up to {} ms)", run_id_, o_.memory_timeout_ms);
    const auto deadline = t0 + milliseconds(o_.memory_timeout_ms);
    auto left = [&] { return duration_cast<milliseconds>(deadline - steady_clock::now()); };
    if (!req_w_.wait_for_matched(left()) || !reply_r_.wait_for_matched(left()) ||
        !restore_r_.wait_for_matched(left()) || !chunk_w_.wait_for_matched(left()) ||
        !committed_r_.wait_for_matched(left()))
      throw Failure(kExitNoMemory, "no learning memory (fjm-memory) answered on domain " +
                                       std::to_string(part_.domain_id()) + " within " +
                                       std::to_string(o_.memory_timeout_ms) + " ms");
    fjm::ResumeRequest req;
    req.run_id(run_id_);
    const std::string hash = fjm::scenario_hash_hex(sc_);
    req.scenario_hash(hash);
    req.new_run(o_.new_run);
    request_id_ = rng_() | 1;  // nonzero: the memory answers a repeated request id again
    req.request_id(request_id_);
    req.scenario_yaml(fjm::scenario_to_yaml(sc_));

    // A volatile sample written right after discovery can miss a reader that has not matched this
    // writer yet on its side: repeat the request (same id; the memory answers a repeat again,
    // without acting twice) until the reply comes.
    const auto t_request = steady_clock::now();
    std::unique_lock<std::mutex> lk(m_);
    for (;;) {
      lk.unlock();
      req_w_.write(req);
      lk.lock();
      if (cv_.wait_for(lk, milliseconds(1000), [&] { return reply_.has_value(); })) break;
      if (steady_clock::now() > deadline)
        throw Failure(kExitNoMemory, "the learning memory did not answer the resume request within " +
                                         std::to_string(o_.memory_timeout_ms) + " ms");
      spdlog::info("no answer to the resume request yet: sending it again");
    }
    const fjm::ResumeReply r = *reply_;
    if (r.status() == fjm::RESUME_REFUSED)
      throw Failure(kExitRefused, "the learning memory refused run '" + run_id_ + "': " + proto::str(r.message()));
    if (r.status() == fjm::RESUME_NEW_RUN || r.last_iteration() < 0) {
      spdlog::info("run '{}' is new (scenario {}){}", run_id_, hash,
                   r.message().size() == 0 ? "" : ": " + proto::str(r.message()));
      return 0;
    }
    // RESUME: the stored trajectory of the last committed iteration comes as restore chunks.
    const int last = r.last_iteration();
    proto::ChunkAssembler as(run_id_, last, n_);
    for (;;) {
      while (!restore_q_.empty()) {
        std::string why;
        if (as.add(restore_q_.front(), &why) == proto::ChunkAssembler::Added::Invalid)
          throw Failure(kExitMemoryError, "bad restore chunk from the memory: " + why);
        restore_q_.pop_front();
      }
      if (as.complete()) break;
      if (!cv_.wait_until(lk, deadline + milliseconds(o_.memory_timeout_ms),
                          [&] { return !restore_q_.empty(); }))
        throw Failure(kExitMemoryError, "the learning memory sent " + std::to_string(as.received()) +
                                            " of " + std::to_string(n_ + 1) +
                                            " stored samples of iteration " + std::to_string(last));
    }
    prev_ = as.take();
    has_prev_ = true;
    spdlog::info("run '{}' resumes at iteration {} (iteration {} restored, {} samples, in {:.1f} ms "
                 "from the request; {:.1f} ms with discovery)",
                 run_id_, r.next_iteration(), last, n_ + 1,
                 duration<double, std::milli>(steady_clock::now() - t_request).count(),
                 duration<double, std::milli>(steady_clock::now() - t0).count());
    return r.next_iteration();
  }

  void on_reply(const fjm::ResumeReply& r) {
    std::lock_guard<std::mutex> lk(m_);
    if (proto::str(r.run_id()) != run_id_ || r.request_id() != request_id_) return;
    reply_ = r;
    cv_.notify_all();
  }
  void on_restore(const fjm::LearningChunk& c) {
    if (proto::str(c.run_id()) != run_id_) return;
    std::lock_guard<std::mutex> lk(m_);
    restore_q_.push_back(c);
    cv_.notify_all();
  }

  // --- one iteration --------------------------------------------------------------------------
  double run_iteration(int k) {
    for (;;) {
      if (fjm::app::stop_requested()) throw Failure(kExitInterrupted, "interrupted");
      wait_for_plant();
      std::unique_lock<std::mutex> lk(m_);
      ctrl_.begin_iteration(k, has_prev_ ? &prev_ : nullptr);
      attempt_ = std::uint32_t(rng_());
      active_ = true;
      last_progress_ = steady_clock::now();
      const auto t0 = last_progress_;
      lk.unlock();
      send_trial(fjm::TRIAL_START, k, attempt_);
      lk.lock();
      while (!ctrl_.done()) {
        cv_.wait_for(lk, milliseconds(50));
        if (fjm::app::stop_requested()) {
          active_ = false;
          lk.unlock();
          send_trial(fjm::TRIAL_ABORT, k, attempt_);
          throw Failure(kExitInterrupted, "interrupted");
        }
        if (!ctrl_.done() && steady_clock::now() - last_progress_ > milliseconds(o_.plant_timeout_ms))
          break;
      }
      if (ctrl_.done()) return duration<double>(steady_clock::now() - t0).count();
      active_ = false;
      const int at = ctrl_.next_tick();
      lk.unlock();
      ++restarts_;
      spdlog::warn("no plant state for {} ms at tick {} of iteration {}: aborting the trial and "
                   "starting iteration {} again", o_.plant_timeout_ms, at, k, k);
      send_trial(fjm::TRIAL_ABORT, k, attempt_);
    }
  }

  void wait_for_plant() {
    const auto t0 = steady_clock::now();
    auto next_log = t0;
    bool waited = false;
    while (!(trial_w_.matched_count() > 0 && cmd_w_.matched_count() > 0 && state_r_.matched_count() > 0)) {
      // No timeout: a controller may be started before its plant. Say so every 10 s.
      if (steady_clock::now() >= next_log) {
        spdlog::info("waiting for the plant (fjm-plant --run-id {}) on domain {}{}", run_id_,
                     part_.domain_id(),
                     waited ? fmt::format(" ({:.0f} s so far)",
                                          duration<double>(steady_clock::now() - t0).count())
                            : "");
        next_log += seconds(10);
      }
      waited = true;
      if (fjm::app::stop_requested()) throw Failure(kExitInterrupted, "interrupted");
      std::this_thread::sleep_for(milliseconds(20));
    }
    if (waited) spdlog::info("plant found");
  }

  void send_trial(int command, int k, std::uint32_t attempt) {
    fjm::TrialCommand c;
    c.run_id(run_id_);
    c.iteration(k);
    c.attempt(attempt);
    c.command(command);
    const auto x0 = fjm::initial_state_for_iteration(sc_.plant, k);
    c.initial_state({x0[0], x0[1], x0[2], x0[3]});
    c.n_ticks(n_);
    c.dt(sc_.timing.dt);
    trial_w_.write(c);
  }

  // Listener of the plant state (a Fast DDS thread): the controller step and the answer.
  void on_state(const fjm::PlantState& s) {
    if (proto::str(s.run_id()) != run_id_) {
      ++foreign_;
      return;
    }
    if (!proto::all_finite(s)) {
      ++non_finite_;
      spdlog::error("plant state of tick {} (iteration {}) has a non-finite number: rejected", s.tick(),
                    s.iteration());
      return;
    }
    std::lock_guard<std::mutex> lk(m_);
    if (!active_ || s.iteration() != ctrl_.iteration() || s.attempt() != attempt_) {
      ++stale_;
      return;
    }
    if (s.tick() != ctrl_.next_tick()) {
      ++out_of_order_;
      return;
    }
    const int i = s.tick();
    const fjm::State x{s.x()[0], s.x()[1], s.x()[2], s.x()[3]};
    const fjm::TickOutput out = ctrl_.step(i, x);
    last_progress_ = steady_clock::now();
    if (out.abort) {
      send_trial(fjm::TRIAL_ABORT, ctrl_.iteration(), attempt_);
      spdlog::info("iteration {}: |eps1| >= kc at tick {}: trial aborted (M1)", ctrl_.iteration(), i);
    } else if (!ctrl_.done()) {
      fjm::ControlCommand c;
      c.run_id(run_id_);
      c.iteration(ctrl_.iteration());
      c.attempt(attempt_);
      c.tick(i);
      c.u(out.u);
      cmd_w_.write(c);
    }
    if (i % o_.trace_every == 0 || ctrl_.done())
      track_w_.write(proto::to_tracking_error(run_id_, ctrl_.iteration(), out.sample));
    if (ctrl_.done()) {
      active_ = false;
      cv_.notify_all();
    }
  }

  // --- commit ---------------------------------------------------------------------------------
  void commit(int k, double wall) {
    const auto t0 = steady_clock::now();
    const fjm::IterationFigures f = ctrl_.figures();
    ctrl_.swap_learning(prev_);  // prev_ = this iteration's samples (the next one's theta_prev)
    has_prev_ = true;
    summary_w_.write(proto::to_summary(run_id_, f, n_, wall));
    const auto chunks = proto::to_chunks(run_id_, prev_);
    const std::uint64_t sum = proto::checksum(prev_);
    for (int attempt = 0;; ++attempt) {
      if (fjm::app::stop_requested()) throw Failure(kExitInterrupted, "interrupted");
      if (attempt > 0) {
        // A memory restarted since: wait until one is there again, then send everything again.
        while (chunk_w_.matched_count() == 0 || committed_r_.matched_count() == 0) {
          if (fjm::app::stop_requested()) throw Failure(kExitInterrupted, "interrupted");
          std::this_thread::sleep_for(milliseconds(50));
        }
        summary_w_.write(proto::to_summary(run_id_, f, n_, wall));
      }
      for (const auto& c : chunks)
        if (!chunk_w_.write(c)) spdlog::warn("learning chunk at tick {} not written", c.first_tick());
      std::unique_lock<std::mutex> lk(m_);
      const bool got = cv_.wait_for(lk, milliseconds(o_.commit_timeout_ms),
                                    [&] { return committed_.count(k) > 0; });
      if (got) {
        const fjm::LearningCommitted c = committed_.at(k);
        if (!c.ok())
          throw Failure(kExitMemoryError, "the memory did not commit iteration " + std::to_string(k) +
                                              ": " + proto::str(c.message()));
        if (c.checksum() != sum || c.samples() != n_ + 1)
          throw Failure(kExitMemoryError,
                        "the memory committed iteration " + std::to_string(k) +
                            " with another checksum or sample count: the stored history differs");
        spdlog::info("iteration {} committed ({} samples) in {:.1f} ms after the trial ({:.3f} s wall)",
                     k, n_ + 1, duration<double, std::milli>(steady_clock::now() - t0).count(), wall);
        return;
      }
      spdlog::warn("the memory has not committed iteration {} within {} ms (memory readers matched: {}); "
                   "sending it again when a memory is there", k, o_.commit_timeout_ms,
                   chunk_w_.matched_count());
    }
  }

  void on_committed(const fjm::LearningCommitted& c) {
    if (proto::str(c.run_id()) != run_id_) return;
    std::lock_guard<std::mutex> lk(m_);
    committed_[c.iteration()] = c;
    cv_.notify_all();
  }

  fjm::Scenario sc_;
  Options o_;
  std::string run_id_;
  int n_;
  fjm::Controller ctrl_;
  fjm::LearningTrajectory prev_;
  bool has_prev_ = false;
  std::mt19937_64 rng_;

  std::mutex m_;
  std::condition_variable cv_;
  bool active_ = false;
  std::uint32_t attempt_ = 0;
  steady_clock::time_point last_progress_{};
  std::uint64_t request_id_ = 0;
  std::optional<fjm::ResumeReply> reply_;
  std::deque<fjm::LearningChunk> restore_q_;
  std::map<int, fjm::LearningCommitted> committed_;
  long foreign_ = 0, stale_ = 0, out_of_order_ = 0, non_finite_ = 0, restarts_ = 0;

  fjm::transport::Participant part_;
  fjm::transport::Writer<fjm::TrialCommand, fjm::TrialCommandPubSubType> trial_w_;
  fjm::transport::Writer<fjm::ControlCommand, fjm::ControlCommandPubSubType> cmd_w_;
  fjm::transport::Writer<fjm::TrackingError, fjm::TrackingErrorPubSubType> track_w_;
  fjm::transport::Writer<fjm::IterationSummary, fjm::IterationSummaryPubSubType> summary_w_;
  fjm::transport::Writer<fjm::LearningChunk, fjm::LearningChunkPubSubType> chunk_w_;
  fjm::transport::Writer<fjm::ResumeRequest, fjm::ResumeRequestPubSubType> req_w_;
  fjm::transport::Reader<fjm::PlantState, fjm::PlantStatePubSubType> state_r_;
  fjm::transport::Reader<fjm::LearningCommitted, fjm::LearningCommittedPubSubType> committed_r_;
  fjm::transport::Reader<fjm::ResumeReply, fjm::ResumeReplyPubSubType> reply_r_;
  fjm::transport::Reader<fjm::LearningChunk, fjm::LearningChunkPubSubType> restore_r_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-controller: the error-tracking adaptive ILC as a DDS service. Runs the scenario's\n"
      "iterations against fjm-plant, stores each in fjm-memory, resumes a known run id."};
  Options o;
  app.add_option("--scenario", o.scenario_path, "Scenario YAML file")->required();
  fjm::app::add_common_options(app, o.common);
  app.add_option("--iterations", o.iterations, "Override timing.iterations")->check(CLI::PositiveNumber);
  app.add_flag("--json", o.json, "Per-iteration JSON lines on stdout (as fjm-sim --json)");
  app.add_flag("--new-run", o.new_run,
               "Start this run id afresh even if the memory knows it (the old history is archived)");
  app.add_option("--trace-every", o.trace_every,
                 "Publish the tracking error every N ticks (default 10)")->check(CLI::PositiveNumber);
  app.add_option("--memory-timeout", o.memory_timeout_ms,
                 "Give up when no learning memory answers within this many ms (default 10000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--plant-timeout", o.plant_timeout_ms,
                 "Restart the iteration when no plant state arrives for this many ms (default 2000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--commit-timeout", o.commit_timeout_ms,
                 "Send an iteration to the memory again after this many ms without a commit (default 5000)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  fjm::app::setup_logging("fjm-controller", o.common.log_level);
  fjm::app::install_signal_handlers();
  try {
    const fjm::Scenario sc = fjm::load_scenario_file(o.scenario_path);
    ControllerService svc(sc, o);
    return svc.run();
  } catch (const Failure& e) {
    spdlog::error("{}", e.what());
    return e.code;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
