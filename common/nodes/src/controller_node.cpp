#include "fjm/nodes/controller_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "fjm/core/plant.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "internal.hpp"

namespace fjm::nodes {

namespace proto = fjm::protocol;
using std::chrono::duration;
using std::chrono::milliseconds;

using detail::ms_between;
using detail::shown;

ControllerNode::ControllerNode(const Scenario& sc, ControllerConfig cfg, ControllerPorts ports)
    : sc_(sc),
      cfg_(std::move(cfg)),
      io_(ports),
      n_(sc.timing.ticks()),
      ctrl_(sc),
      rng_(cfg_.seed),
      last_(cfg_.iterations > 0 ? cfg_.iterations : sc.timing.iterations) {}

std::vector<IterationFigures> ControllerNode::take_results() {
  std::vector<IterationFigures> out;
  out.swap(results_);
  return out;
}

void ControllerNode::fail(int code, std::string message) {
  phase_ = Phase::Finished;
  pending_ = false;
  exit_code_ = code;
  message_ = std::move(message);
}

// --- resume handshake -------------------------------------------------------------------------

void ControllerNode::start(TimePoint now) {
  if (phase_ != Phase::Idle) return;
  t_start_ = now;
  deadline_ = now + cfg_.memory_timeout;
  spdlog::info("run '{}': looking for the learning memory (up to {} ms)", cfg_.run_id,
               cfg_.memory_timeout.count());
  request_.run_id(cfg_.run_id);
  request_.scenario_hash(scenario_hash_hex(sc_));
  request_.new_run(cfg_.new_run);
  request_id_ = rng_() | 1;  // nonzero: the memory answers a repeated request id again
  request_.request_id(request_id_);
  request_.scenario_yaml(scenario_to_yaml(sc_));
  phase_ = Phase::Discovering;
  on_timer(now);
}

void ControllerNode::send_request(TimePoint now) {
  io_.request.publish(request_);
  last_request_ = now;
}

void ControllerNode::on_reply(const ResumeReply& r, TimePoint now) {
  if (!memory_filter_.same_run(proto::str(r.run_id()), cfg_.run_id)) return;
  if (phase_ != Phase::Requesting || r.request_id() != request_id_) {
    // A reply to another controller of this run id, or a repeat of one already taken.
    memory_filter_.reject(Reject::Stale, cfg_.run_id, "resume reply to another request");
    return;
  }
  accept_reply(r, now);
}

void ControllerNode::accept_reply(const ResumeReply& r, TimePoint now) {
  const std::string hash = proto::str(request_.scenario_hash());
  if (r.status() == RESUME_REFUSED)
    return fail(kExitRefused, "the learning memory refused run '" + cfg_.run_id +
                                  "': " + proto::str(r.message()));
  if (r.status() == RESUME_NEW_RUN) {
    spdlog::info("run '{}' is new (scenario {}){}", cfg_.run_id, hash,
                 r.message().size() == 0 ? "" : ": " + proto::str(r.message()));
    early_restore_.clear();
    first_ = 0;
    return begin_waiting_plant(0, now);
  }
  if (r.last_iteration() < 0) {
    // RESUME with nothing to restore: no iteration committed yet, or (on_abort:
    // last_completed) none completed: the next iteration learns from zero.
    const int next = std::max(0, r.next_iteration());
    spdlog::info("run '{}' resumes at iteration {} with nothing to learn from (scenario {}){}",
                 cfg_.run_id, next, hash,
                 r.message().size() == 0 ? "" : ": " + proto::str(r.message()));
    early_restore_.clear();
    has_prev_ = false;
    first_ = next;
    return begin_waiting_plant(next, now);
  }
  // RESUME: the stored trajectory of the last committed iteration comes as restore chunks.
  reply_ = r;
  assembler_ = proto::ChunkAssembler(cfg_.run_id, r.last_iteration(), n_);
  phase_ = Phase::Restoring;
  restore_deadline_ = deadline_ + cfg_.memory_timeout;
  std::deque<LearningChunk> early;
  early.swap(early_restore_);
  for (const auto& c : early) {
    add_restore(c, now);
    if (phase_ != Phase::Restoring) return;
  }
}

void ControllerNode::on_restore(const LearningChunk& c, TimePoint now) {
  if (!memory_filter_.same_run(proto::str(c.run_id()), cfg_.run_id)) return;
  // Every field checked before the chunk is kept or indexed (a malformed chunk crashed
  // the controller, or ended the run). Only a malformed chunk of the restore this controller
  // is waiting for fails the resume; any other one is rejected and counted.
  if (std::string why = proto::check_chunk(c, n_ + 1); !why.empty()) {
    const std::string what = "restore chunk of iteration " + std::to_string(c.iteration()) +
                             " at tick " + std::to_string(c.first_tick()) + ": " + why;
    if (phase_ == Phase::Restoring && c.iteration() == assembler_.iteration())
      return fail(kExitMemoryError, "bad restore chunk from the memory (" + what + ")");
    if (phase_ == Phase::Discovering || phase_ == Phase::Requesting) restore_malformed_ = what;
    memory_filter_.reject(Reject::Malformed, cfg_.run_id, what + " (rejected)",
                          spdlog::level::warn);
    return;
  }
  if (phase_ == Phase::Discovering || phase_ == Phase::Requesting) {
    // The reply may come after its chunks: kept, as many as a whole restore has (twice over).
    const std::size_t whole = std::size_t(n_ + proto::kChunkTicks) / proto::kChunkTicks;
    if (early_restore_.size() >= 2 * whole + 8) {
      memory_filter_.reject(Reject::Stale, cfg_.run_id,
                            "restore chunk before the reply: " + std::to_string(early_restore_.size()) +
                                " kept already (rejected)",
                            spdlog::level::warn);
      return;
    }
    early_restore_.push_back(c);
    return;
  }
  if (phase_ != Phase::Restoring) {
    memory_filter_.reject(Reject::Stale, cfg_.run_id, "restore chunk after the resume");
    return;
  }
  add_restore(c, now);
}

void ControllerNode::add_restore(const LearningChunk& c, TimePoint now) {
  std::string why;
  switch (assembler_.add(c, &why)) {
    case proto::ChunkAssembler::Added::Invalid:  // (checked in on_restore: cannot happen)
      return fail(kExitMemoryError, "bad restore chunk from the memory: " + why);
    case proto::ChunkAssembler::Added::Duplicate:
      memory_filter_.reject(Reject::Duplicate, cfg_.run_id,
                            "restore chunk at tick " + std::to_string(c.first_tick()));
      return;
    case proto::ChunkAssembler::Added::Foreign:
      memory_filter_.reject(Reject::Stale, cfg_.run_id,
                            "restore chunk of iteration " + std::to_string(c.iteration()));
      return;
    case proto::ChunkAssembler::Added::Ok:
      break;
  }
  if (!assembler_.complete()) return;
  const int last = assembler_.iteration();
  prev_ = assembler_.take();
  has_prev_ = true;
  const int next = reply_->next_iteration();
  spdlog::info("run '{}' resumes at iteration {} (iteration {} restored, {} samples, in {:.1f} ms "
               "from the request; {:.1f} ms with discovery)",
               cfg_.run_id, next, last, n_ + 1, ms_between(t_request_, now),
               ms_between(t_start_, now));
  first_ = next;
  begin_waiting_plant(next, now);
}

// --- trials -----------------------------------------------------------------------------------

void ControllerNode::begin_waiting_plant(int k, TimePoint now) {
  k_ = k;
  if (k >= last_) return finish();
  const State x0 = initial_state_for_iteration(sc_.plant, k);
  if (!plausible(x0))
    return fail(kExitUsage,
                fmt::format("the initial state of iteration {} [{}, {}, {}, {}] is outside the "
                            "plausible envelope ({}): no trial of it could run",
                            k, x0[0], x0[1], x0[2], x0[3], envelope()));
  phase_ = Phase::WaitingPlant;
  wait_since_ = next_wait_log_ = now;
  waited_ = false;
  pending_ = true;  // start at once if the plant is there
}

void ControllerNode::begin_trial(TimePoint now) {
  ctrl_.begin_iteration(k_, has_prev_ ? &prev_ : nullptr);
  attempt_ = std::uint32_t(rng_());
  trace_.clear();
  trace_.reserve(std::size_t(n_ / cfg_.trace_every + 2));  // no allocation in on_state
  phase_ = Phase::Trial;
  t_trial_ = last_progress_ = now;
  state_writers_ = io_.state.matched();
  new_plant_at_.reset();
  chunk_readers_ = io_.chunks.matched();
  memory_joined_at_.reset();
  send_trial(TRIAL_START, k_, attempt_);
}

void ControllerNode::send_trial(int command, int k, std::uint32_t attempt) {
  TrialCommand c;
  c.run_id(cfg_.run_id);
  c.iteration(k);
  c.attempt(attempt);
  c.command(command);
  const auto x0 = initial_state_for_iteration(sc_.plant, k);
  c.initial_state({x0[0], x0[1], x0[2], x0[3]});
  c.n_ticks(n_);
  c.dt(sc_.timing.dt);
  io_.trial.publish(c);
}

// The low-latency path: the controller step and the answer, in the caller's (listener's) thread.
bool ControllerNode::plausible(const State& x) const {
  // (!(a <= b) is true for NaN too)
  return std::fabs(x[0]) <= cfg_.max_angle && std::fabs(x[2]) <= cfg_.max_angle &&
         std::fabs(x[1]) <= cfg_.max_velocity && std::fabs(x[3]) <= cfg_.max_velocity;
}

std::string ControllerNode::envelope() const {
  return fmt::format("|q1|, |q2| <= {} rad, |q1'|, |q2'| <= {} rad/s; --max-angle, --max-velocity",
                     cfg_.max_angle, cfg_.max_velocity);
}

// "run 'b' (49 states), run 'c' (1 state)" or "" when no plant state of another run came.
std::string ControllerNode::seen_runs() const {
  std::string out;
  for (const auto& [id, count] : foreign_runs_) {
    if (!out.empty()) out += ", ";
    out += fmt::format("run '{}' ({} state{})", shown(id), count, count == 1 ? "" : "s");
  }
  return out;
}

std::string ControllerNode::memory_matched() const {
  return fmt::format("fjm/resume_request {}, fjm/resume_reply {}, fjm/learning_restore {}, "
                     "fjm/learning_chunk {}, fjm/learning_committed {}",
                     io_.request.matched(), io_.reply.matched(), io_.restore.matched(),
                     io_.chunks.matched(), io_.committed.matched());
}

std::string ControllerNode::plant_matched() const {
  return fmt::format("fjm/trial_command {}, fjm/control_command {}, fjm/plant_state {}", io_.trial.matched(),
                     io_.command.matched(), io_.state.matched());
}

bool ControllerNode::handshake_stalled(TimePoint now, const char* waiting_for) {
  if (handshakes_ == nullptr || cfg_.handshake_stall.count() <= 0) return false;
  const auto since = handshakes_->oldest_pending();
  if (!since || now - *since < cfg_.handshake_stall) return false;
  spdlog::warn("a DDS-Security handshake has been pending for {:.1f} s while waiting for {} "
               "(a Fast DDS 2.9.1 handshake that hung: deploy/DEPLOYMENT.md 10.8): starting this "
               "controller's DDS participant again",
               duration<double>(now - *since).count(), waiting_for);
  phase_ = Phase::Finished;
  pending_ = false;
  new_participant_ = true;
  message_ = "DDS-Security handshake pending (new participant)";
  return true;
}

void ControllerNode::foreign_state(const std::string& run_id) {
  auto it = foreign_runs_.find(run_id);
  if (it != foreign_runs_.end()) {
    ++it->second;
    return;
  }
  if (foreign_runs_.size() >= kMaxForeignRuns) return;  // counted by the filter only
  foreign_runs_.emplace(run_id, 1);
  spdlog::warn("plant state of run '{}' ignored: this controller runs '{}' (a plant on domain {} "
               "serves run '{}')",
               shown(run_id), shown(cfg_.run_id), cfg_.domain_id, shown(run_id));
}

void ControllerNode::on_state(const PlantState& s, TimePoint now) {
  if (!proto::same_id(s.run_id(), cfg_.run_id) && !state_filter_.same_run(proto::str(s.run_id()), cfg_.run_id))
    return foreign_state(proto::str(s.run_id()));
  if (!proto::all_finite(s)) {  // (the message only then: this is the per-tick path)
    state_filter_.finite(false, cfg_.run_id,
                         "plant state of tick " + std::to_string(s.tick()) + " (iteration " +
                             std::to_string(s.iteration()) + ")");
    return;
  }
  if (!state_filter_.active_trial(phase_ == Phase::Trial, s.iteration(), s.attempt(),
                                  ctrl_.iteration(), attempt_, cfg_.run_id))
    return;
  if (!plant_.first_of_trial((std::uint64_t(std::uint32_t(ctrl_.iteration())) << 32) | attempt_,
                             cfg_.run_id, "state of tick", s.tick()))
    return;
  if (!state_filter_.in_order(s.tick(), ctrl_.next_tick(), cfg_.run_id)) return;
  const int i = s.tick();
  const State x{s.x()[0], s.x()[1], s.x()[2], s.x()[3]};
  if (!plausible(x)) {
    // A fault of the sensor or the plant, not of the law: never stepped, never stored; the
    // trial is aborted and the iteration starts again (as after a plant timeout).
    ++implausible_;
    ++restarts_;
    state_filter_.reject(
        Reject::OutOfRange, cfg_.run_id,
        fmt::format("plant state of tick {} (iteration {}) [{}, {}, {}, {}] outside the plausible "
                    "envelope ({}): rejected, the trial is aborted and the iteration started again",
                    i, k_, x[0], x[1], x[2], x[3], envelope()),
        spdlog::level::err);
    restart_iteration(now);
    not_before_ = now + cfg_.implausible_delay;
    return;
  }
  // The command goes out before the law's estimates advance (Controller::control, then
  // advance): the plant waits for nothing but u. The same bits as Controller::step.
  const TickOutput out = ctrl_.control(i, x);
  if (!out.abort && !ctrl_.done() && i < ctrl_.n()) {  // no command after tick n
    ControlCommand c;
    c.run_id(cfg_.run_id);
    c.iteration(ctrl_.iteration());
    c.attempt(attempt_);
    c.tick(i);
    c.u(out.u);
    io_.command.publish(c);
  }
  ctrl_.advance();
  // plant.measurement (simulation only): the plant's true state, for the true-state figures.
  if (sc_.plant.measurement)
    ctrl_.observe_truth(out.sample, State{s.x_true()[0], s.x_true()[1], s.x_true()[2], s.x_true()[3]});
  last_progress_ = now;
  if (out.abort) {
    send_trial(TRIAL_ABORT, ctrl_.iteration(), attempt_);
    spdlog::info("iteration {}: |eps1| >= kc at tick {}: trial aborted (M1)", ctrl_.iteration(), i);
  }
  if (i % cfg_.trace_every == 0 || ctrl_.done()) {
    trace_.push_back(proto::to_tracking_error(cfg_.run_id, ctrl_.iteration(), out.sample));
    io_.tracking.publish(trace_.back());
  }
  if (ctrl_.done()) {
    wall_ = duration<double>(now - t_trial_).count();
    phase_ = Phase::CommitPending;  // published from on_timer, not from this (listener) thread
    pending_ = true;
  }
}

// --- commit -----------------------------------------------------------------------------------

// The trace of the trial being committed, again (a restarted memory lost what it buffered; one
// that still has it drops its buffer when the trace restarts at tick 0).
void ControllerNode::send_trace() {
  for (const auto& e : trace_)
    if (!io_.tracking.publish(e)) spdlog::warn("tracking error of tick {} not written", e.tick());
}

void ControllerNode::send_commit() {
  io_.summary.publish(summary_);
  for (const auto& c : chunks_)
    if (!io_.chunks.publish(c)) spdlog::warn("learning chunk at tick {} not written", c.first_tick());
}

void ControllerNode::on_committed(const LearningCommitted& c, TimePoint now) {
  if (!memory_filter_.same_run(proto::str(c.run_id()), cfg_.run_id)) return;
  if ((phase_ != Phase::Committing && phase_ != Phase::Resending) || c.iteration() != k_) {
    // A repeated commit of an earlier iteration (after a resend), or one for another controller.
    memory_filter_.reject(Reject::Stale, cfg_.run_id,
                          "commit of iteration " + std::to_string(c.iteration()));
    return;
  }
  if (!c.ok())
    return fail(kExitMemoryError, "the memory did not commit iteration " + std::to_string(k_) +
                                      ": " + proto::str(c.message()));
  if (c.checksum() != checksum_ || c.samples() != n_ + 1)
    return fail(kExitMemoryError,
                "the memory committed iteration " + std::to_string(k_) +
                    " with another checksum or sample count: the stored history differs");
  spdlog::info("iteration {} committed ({} samples) in {:.1f} ms after the trial ({:.3f} s wall)",
               k_, n_ + 1, ms_between(t_commit_, now), wall_);
  results_.push_back(ctrl_.figures());
  begin_waiting_plant(k_ + 1, now);
}

void ControllerNode::finish() {
  send_trial(TRIAL_STOP, last_, 0);
  std::string line = "run '" + cfg_.run_id + "' complete: iterations 0.." + std::to_string(last_ - 1) +
                     " (" + std::to_string(last_ - first()) + " in this process); ignored plant states: " +
                     state_filter_.summary() + "; " + std::to_string(restarts_) + " restarted trials" +
                         (plant_.refused() ? "; " + plant_.summary() : "");
  if (implausible_ > 0)
    line += " (" + std::to_string(implausible_) + " after an implausible plant state)";
  if (memory_filter_.total() > 0) line += "; ignored memory samples: " + memory_filter_.summary();
  if (!foreign_runs_.empty()) spdlog::info("plant states of other runs seen: {}", seen_runs());
  spdlog::info("{}", line);
  phase_ = Phase::Finished;
  pending_ = false;
  exit_code_ = kExitOk;
}

// --- timer ------------------------------------------------------------------------------------

void ControllerNode::on_timer(TimePoint now) {
  pending_ = false;
  note_memory_joined(now);
  switch (phase_) {
    case Phase::Idle:
    case Phase::Finished:
      return;
    case Phase::Discovering:
      return look_for_memory(now);
    case Phase::Requesting:
      return repeat_request(now);
    case Phase::Restoring:
      return check_restore(now);
    case Phase::WaitingPlant:
      return wait_for_plant(now);
    case Phase::Trial:
      return watch_trial(now);
    case Phase::CommitPending:
      return commit_trial(now);
    case Phase::Committing:
      return await_commit(now);
    case Phase::Resending:
      return resend_commit(now);
  }
}

void ControllerNode::note_memory_joined(TimePoint now) {
  // A chunk reader matched since the trial started: a (restarted) memory that missed trace rows.
  const int readers = io_.chunks.matched();
  if (readers > chunk_readers_) memory_joined_at_ = now;
  chunk_readers_ = readers;
}

void ControllerNode::look_for_memory(TimePoint now) {
  if (io_.request.matched() > 0 && io_.reply.matched() > 0 && io_.restore.matched() > 0 &&
      io_.chunks.matched() > 0 && io_.committed.matched() > 0) {
    // A volatile sample written right after discovery can miss a reader that has not matched
    // this writer yet on its side: the request is repeated (same id; the memory answers a
    // repeat again, without acting twice) until the reply comes.
    phase_ = Phase::Requesting;
    t_request_ = now;
    request_wait_ = std::min(cfg_.request_repeat_first, cfg_.request_repeat);
    spdlog::info("learning memory found: resume request sent ({:.1f} ms after the start)",
                 ms_between(t_start_, now));
    send_request(now);
  } else if (handshake_stalled(now, "the learning memory")) {
    return;
  } else if (now > deadline_) {
    fail(kExitNoMemory, "no learning memory (fjm-memory) answered on domain " +
                            std::to_string(cfg_.domain_id) + " within " +
                            std::to_string(cfg_.memory_timeout.count()) +
                            " ms (peers matched per topic: " + memory_matched() + ")");
  }
}

void ControllerNode::repeat_request(TimePoint now) {
  if (now > deadline_)
    return fail(kExitNoMemory, "the learning memory did not answer the resume request within " +
                                   std::to_string(cfg_.memory_timeout.count()) + " ms");
  if (now - last_request_ >= request_wait_) {
    spdlog::info("no answer to the resume request within {} ms: sending it again",
                 request_wait_.count());
    request_wait_ = std::min(2 * request_wait_, cfg_.request_repeat);
    send_request(now);
  }
}

void ControllerNode::check_restore(TimePoint now) {
  if (now > restore_deadline_)
    fail(kExitMemoryError, "the learning memory sent " + std::to_string(assembler_.received()) +
                               " of " + std::to_string(n_ + 1) + " stored samples of iteration " +
                               std::to_string(assembler_.iteration()) +
                               (restore_malformed_.empty()
                                    ? std::string()
                                    : " (a malformed one came before the reply: " +
                                          restore_malformed_ + ")"));
}

void ControllerNode::wait_for_plant(TimePoint now) {
  if (now < not_before_) return;  // after an implausible state
  if (io_.trial.matched() > 0 && io_.command.matched() > 0 && io_.state.matched() > 0) {
    if (waited_) spdlog::info("plant found");
    return begin_trial(now);
  }
  if (handshake_stalled(now, "the plant")) return;
  // No timeout: a controller may be started before its plant. Say so every plant_wait_log.
  if (now >= next_wait_log_) {
    // A plant half seen (some of its topics matched, not all: discovery or, secured, the
    // endpoints' key exchange not finished): which ones.
    const bool partly = io_.trial.matched() > 0 || io_.command.matched() > 0 || io_.state.matched() > 0;
    spdlog::info("waiting for the plant (fjm-plant --run-id {}) on domain {}{}{}{}", cfg_.run_id,
                 cfg_.domain_id,
                 waited_ ? fmt::format(" ({:.0f} s so far)", duration<double>(now - wait_since_).count())
                         : "",
                 foreign_runs_.empty() ? "" : "; plant states seen of " + seen_runs(),
                 partly ? "; peers matched per topic: " + plant_matched() : "");
    next_wait_log_ += cfg_.plant_wait_log;
  }
  waited_ = true;
}

void ControllerNode::restart_iteration(TimePoint now) {
  send_trial(TRIAL_ABORT, k_, attempt_);
  begin_waiting_plant(k_, now);
}

bool ControllerNode::new_plant_stalled(TimePoint now) {
  const int writers = io_.state.matched();
  if (writers > state_writers_ && !new_plant_at_) new_plant_at_ = now;
  state_writers_ = writers;
  // States came after that match: this trial's plant is alive (the new writer is another's).
  if (new_plant_at_ && last_progress_ > *new_plant_at_) new_plant_at_.reset();
  return new_plant_at_ && now - *new_plant_at_ >= cfg_.new_plant_settle &&
         now - last_progress_ > cfg_.new_plant_stall;
}

void ControllerNode::watch_trial(TimePoint now) {
  if (new_plant_stalled(now)) {
    ++restarts_;
    spdlog::warn("a plant matched during iteration {} and no plant state came for {:.0f} ms "
                 "at tick {}: aborting the trial and starting iteration {} again",
                 k_, ms_between(last_progress_, now), ctrl_.next_tick(), k_);
    return restart_iteration(now);
  }
  if (now - last_progress_ <= cfg_.plant_timeout) return;
  // Not one state of this attempt and a handshake hanging: maybe with this run's plant
  // (the plant matched is another run's); a new participant rather than a new trial.
  if (ctrl_.next_tick() == 0 && handshake_stalled(now, "this run's plant")) {
    send_trial(TRIAL_ABORT, k_, attempt_);
    return;
  }
  ++restarts_;
  if (ctrl_.next_tick() == 0)  // not one state of this attempt: is there a plant of this run?
    spdlog::warn("no plant answers run '{}': no state of iteration {} within {} ms of its "
                 "start ({} plant state writers matched on domain {}; {})",
                 cfg_.run_id, k_, cfg_.plant_timeout.count(), io_.state.matched(),
                 cfg_.domain_id,
                 foreign_runs_.empty()
                     ? std::string("no plant state of any run seen")
                     : "plant states seen of " + seen_runs() +
                           ": a plant started with another --run-id?");
  spdlog::warn("no plant state for {} ms at tick {} of iteration {}: aborting the trial and "
               "starting iteration {} again",
               cfg_.plant_timeout.count(), ctrl_.next_tick(), k_, k_);
  restart_iteration(now);
}

void ControllerNode::take_learning(const IterationFigures& f) {
  const bool aborted_teaches_nothing =
      sc_.controller.on_abort == OnAbort::LastCompleted && f.abort_tick >= 0;
  if (aborted_teaches_nothing && sc_.controller.model_adaptation) {
    // ... with model_adaptation: the last completed theta_hat, delta_hat (zero if none) and
    // this trial's model state, committed and learned from (as Simulator::run_iteration).
    carry_model_after_abort(prev_, has_prev_, ctrl_.learning());
    has_prev_ = true;
    chunks_ = proto::to_chunks(cfg_.run_id, prev_);
    checksum_ = fjm::checksum(prev_);
  } else if (aborted_teaches_nothing) {
    // An aborted iteration teaches nothing (on_abort: last_completed): it is committed, and
    // prev_ stays the last completed iteration (or none).
    chunks_ = proto::to_chunks(cfg_.run_id, ctrl_.learning());
    checksum_ = fjm::checksum(ctrl_.learning());
  } else {
    ctrl_.swap_learning(prev_);  // prev_ = this iteration's samples (the next one's theta_prev)
    has_prev_ = true;
    chunks_ = proto::to_chunks(cfg_.run_id, prev_);
    checksum_ = fjm::checksum(prev_);
  }
}

void ControllerNode::commit_trial(TimePoint now) {
  t_commit_ = now;
  const IterationFigures& f = ctrl_.figures();
  // A non-finite number ended the trial (Controller: figures().invalid()): the run is
  // invalid. The plant is stopped, nothing of the iteration is sent to the memory, and the
  // run ends (a restart would compute the same numbers again).
  if (f.invalid()) {
    send_trial(TRIAL_ABORT, k_, attempt_);
    return fail(kExitError, nonfinite_message(f));
  }
  summary_ = proto::to_summary(cfg_.run_id, f, n_, wall_);
  take_learning(f);
  send_commit();
  commit_sent_ = now;
  phase_ = Phase::Committing;
}

void ControllerNode::await_commit(TimePoint now) {
  if (memory_joined_at_ && now - *memory_joined_at_ >= cfg_.new_memory_settle) {
    spdlog::warn("a learning memory matched {:.0f} ms after iteration {}'s trial started "
                 "(memory readers matched: {}): sending its trace and the iteration again",
                 ms_between(t_trial_, *memory_joined_at_), k_, io_.chunks.matched());
    phase_ = Phase::Resending;
    return on_timer(now);
  }
  if (now - commit_sent_ >= cfg_.commit_timeout) {
    spdlog::warn("the memory has not committed iteration {} within {} ms (memory readers "
                 "matched: {}); sending it again when a memory is there",
                 k_, cfg_.commit_timeout.count(), io_.chunks.matched());
    phase_ = Phase::Resending;
    on_timer(now);
  }
}

void ControllerNode::resend_commit(TimePoint now) {
  // A memory restarted since: wait until one is there again, then send everything again.
  if (io_.chunks.matched() > 0 && io_.committed.matched() > 0 && io_.tracking.matched() > 0) {
    send_trace();  // before the summary and the chunks: the memory commits on those
    send_commit();
    memory_joined_at_.reset();
    commit_sent_ = now;
    phase_ = Phase::Committing;
  }
}

void ControllerNode::interrupt(TimePoint) {
  if (phase_ == Phase::Finished) return;
  if (phase_ == Phase::Trial) send_trial(TRIAL_ABORT, k_, attempt_);
  fail(kExitInterrupted, "interrupted");
}

}  // namespace fjm::nodes
