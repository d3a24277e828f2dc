// ControllerNode: fjm-controller's side of the lockstep protocol
// (deploy/docs/architecture.md) as a plain class fed by events: no DDS, no thread, no sleeping,
// no waiting.
//
// A run: Discovering (every memory link matched) -> Requesting (ResumeRequest) -> Restoring
// (RESUME with a stored iteration: its restore chunks) -> per iteration k: WaitingPlant -> Trial
// -> CommitPending -> Committing (-> Resending) -> k + 1 ... -> Finished.
//
// Guarantees:
//  - exit_code(): kExitOk every iteration committed (TrialCommand STOP sent); kExitUsage an
//    initial state outside the plausible envelope; kExitRefused the memory refused the run;
//    kExitNoMemory no memory, or no reply, within memory_timeout; kExitMemoryError a malformed
//    restore chunk of the awaited iteration, a restore not complete within another
//    memory_timeout, or a commit that failed or came back with another checksum or sample
//    count; kExitError a non-finite trial (nothing of it sent to the memory);
//    kExitInterrupted interrupt().
//  - One nonzero request id per node, repeated (request_repeat_first, doubling up to
//    request_repeat) until its reply; replies and restore chunks of other requests, iterations
//    or runs are counted in memory_filter(), never used.
//  - Each trial has a new random attempt id. A plant state is stepped only if it is of this
//    run, trial and attempt, in order, finite and inside the plausible envelope; the others are
//    counted in state_filter() (other run ids also per run id). An implausible state, no state
//    for plant_timeout, or a plant matched during the trial whose states stopped aborts the
//    trial and restarts the iteration (restarts()). A stepped state is answered inside
//    on_state (a ControlCommand, none after tick n); a tracking-error row goes out every
//    trace_every ticks and at the last; an M1 abort (|eps1| >= kc) sends ABORT and ends the
//    trial.
//  - The commit (summary, then learning chunks) is published from on_timer only; iteration k
//    counts as done when LearningCommitted returns its checksum and n + 1 samples. Without an
//    answer (commit_timeout, or a memory matched since the trial began), the trace of the trial,
//    the summary and the chunks are sent again once a memory is matched.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "fjm.h"
#include "fjm/core/controller.hpp"
#include "fjm/core/learning_trajectory.hpp"
#include "fjm/cli/exit_codes.hpp"
#include "fjm/nodes/port.hpp"
#include "fjm/nodes/sample_filter.hpp"
#include "fjm/nodes/sole_writer.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/core/scenario.hpp"

namespace fjm::nodes {

struct ControllerConfig {
  std::string run_id = "default";
  int iterations = 0;  // 0: the scenario's timing.iterations
  bool new_run = false;
  int trace_every = 10;
  std::chrono::milliseconds memory_timeout{10000};
  std::chrono::milliseconds plant_timeout{2000};
  // A plant state writer matched during a trial, with no state since it matched and none for
  // new_plant_stall: the iteration restarts new_plant_settle after the match (not after
  // plant_timeout).
  std::chrono::milliseconds new_plant_settle{300};
  std::chrono::milliseconds new_plant_stall{200};
  std::chrono::milliseconds commit_timeout{5000};
  // A chunk reader matched since the trial started, while a commit is awaited: the trace and
  // the iteration are sent again new_memory_settle after the match (not after commit_timeout).
  std::chrono::milliseconds new_memory_settle{500};
  // An unanswered resume request is repeated after request_repeat_first, then after twice the
  // wait before each time, at most request_repeat.
  std::chrono::milliseconds request_repeat_first{250};
  std::chrono::milliseconds request_repeat{1000};
  std::chrono::milliseconds plant_wait_log{10000};
  std::uint64_t seed = 0;  // request and attempt ids (the program seeds it from random_device)
  int domain_id = 0;       // for messages only
  // The plausible envelope of a plant state [rad, rad/s]: outside it a state is refused.
  double max_angle = 100.0;
  double max_velocity = 1e4;
  // After a trial aborted for an implausible state, the next START waits this long (a broken
  // sensor does not make the controller and the plant spin).
  std::chrono::milliseconds implausible_delay{200};
  // With watch_handshakes(): a DDS-Security handshake pending this long while the memory or
  // the plant is waited for (or in a trial with no state within plant_timeout) finishes the node
  // with wants_new_participant() (0: never; fjm/transport/handshake_watch.hpp).
  std::chrono::milliseconds handshake_stall{0};
};

// What the node publishes on and which readers it asks for matched writers.
struct ControllerPorts {
  Outbox<TrialCommand>& trial;
  Outbox<ControlCommand>& command;
  Outbox<TrackingError>& tracking;
  Outbox<IterationSummary>& summary;
  Outbox<LearningChunk>& chunks;
  Outbox<ResumeRequest>& request;
  const Link& state;      // fjm/plant_state reader
  const Link& committed;  // fjm/learning_committed reader
  const Link& reply;      // fjm/resume_reply reader
  const Link& restore;    // fjm/learning_restore reader
};

class ControllerNode {
 public:
  enum class Phase {
    Idle,          // before start()
    Discovering,   // waiting for the memory's endpoints
    Requesting,    // resume request sent, no reply yet
    Restoring,     // RESUME: collecting the restore chunks
    WaitingPlant,  // iteration k ready, waiting for the plant's endpoints
    Trial,         // iteration k running
    CommitPending, // trial over: summary + chunks to send on the next on_timer
    Committing,    // sent, waiting for LearningCommitted
    Resending,     // no commit within the timeout: waiting for a memory to send again
    Finished,
  };

  ControllerNode(const Scenario& sc, ControllerConfig cfg, ControllerPorts ports);

  // Events; `now` is the current time of the owner's clock.
  // @pre calls are serialised by the owner (port.hpp); `now` never goes back.
  // start(): once, from Idle (later calls do nothing). interrupt(): sends ABORT if a trial is
  // active, then finished() with kExitInterrupted.
  void start(TimePoint now);
  void on_state(const PlantState& s, TimePoint now);
  void on_reply(const ResumeReply& r, TimePoint now);
  void on_restore(const LearningChunk& c, TimePoint now);
  void on_committed(const LearningCommitted& c, TimePoint now);
  void on_timer(TimePoint now);
  void interrupt(TimePoint now);

  // True when on_timer has work to do now, or the node has finished (the owner wakes its timer
  // loop at once).
  bool has_pending_work() const { return pending_ || phase_ == Phase::Finished; }
  bool finished() const { return phase_ == Phase::Finished; }
  // Finished because a handshake hung (ControllerConfig::handshake_stall): the caller makes a new
  // participant and a new node; nothing of this run is lost (every iteration done is committed).
  bool wants_new_participant() const { return new_participant_; }
  // The handshakes of this node's participant (optional; it must outlive the node).
  void watch_handshakes(const Handshakes& h) { handshakes_ = &h; }
  int exit_code() const { return exit_code_; }
  const std::string& message() const { return message_; }

  // Set once the resume handshake is over: the iterations this process runs are first()..last()-1.
  bool resumed() const { return first_.has_value(); }
  int first() const { return first_.value_or(0); }
  int last() const { return last_; }
  // The figures of every committed iteration, in order (the program prints them).
  std::vector<IterationFigures> take_results();

  Phase phase() const { return phase_; }
  int iteration() const { return k_; }
  std::uint32_t attempt() const { return attempt_; }
  std::uint64_t request_id() const { return request_id_; }
  long restarts() const { return restarts_; }
  const SampleFilter& state_filter() const { return state_filter_; }
  // The plant participant of each trial (the sender of its first state): states of another
  // participant are refused (fjm/nodes/sole_writer.hpp).
  const SoleWriter& plant_writers() const { return plant_; }
  const SampleFilter& memory_filter() const { return memory_filter_; }
  // Plant states of other run ids, per run id (at most kMaxForeignRuns run ids are kept).
  static constexpr std::size_t kMaxForeignRuns = 16;
  const std::map<std::string, long>& foreign_plant_runs() const { return foreign_runs_; }
  // Plant states refused as outside the plausible envelope (each aborted and restarted a trial).
  long implausible_states() const { return implausible_; }
  // The tracking-error rows published in the current (or last) trial: resent with the commit.
  const std::vector<TrackingError>& trace() const { return trace_; }
  bool has_previous() const { return has_prev_; }
  const LearningTrajectory& previous() const { return prev_; }
  // Wall time of the last trial [s] (START to the last state).
  double last_wall() const { return wall_; }

 private:
  void send_request(TimePoint now);
  void begin_waiting_plant(int k, TimePoint now);
  void begin_trial(TimePoint now);
  void send_trial(int command, int k, std::uint32_t attempt);
  void send_commit();
  void send_trace();
  void foreign_state(const std::string& run_id);
  bool plausible(const State& x) const;
  std::string envelope() const;
  std::string seen_runs() const;
  // "fjm/resume_request 1, fjm/resume_reply 0, ...": the peers matched on each of the memory's (or the
  // plant's) topics, for the messages that say a peer was not found (which half of it was seen).
  std::string memory_matched() const;
  std::string plant_matched() const;
  // A handshake pending for cfg_.handshake_stall: finishes the node with wants_new_participant().
  bool handshake_stalled(TimePoint now, const char* waiting_for);
  void accept_reply(const ResumeReply& r, TimePoint now);
  void add_restore(const LearningChunk& c, TimePoint now);
  // on_timer's step for each phase.
  void note_memory_joined(TimePoint now);
  void look_for_memory(TimePoint now);
  void repeat_request(TimePoint now);
  void check_restore(TimePoint now);
  void wait_for_plant(TimePoint now);
  void watch_trial(TimePoint now);
  void commit_trial(TimePoint now);
  void await_commit(TimePoint now);
  void resend_commit(TimePoint now);
  // True when a plant state writer matched during the trial and its states stopped (the
  // new_plant_* settings); updates the match count.
  bool new_plant_stalled(TimePoint now);
  // Sets chunks_ and checksum_ (and prev_) from the finished trial, by controller.on_abort.
  void take_learning(const IterationFigures& f);
  // Aborts the active trial and waits for the plant to start iteration k_ again.
  void restart_iteration(TimePoint now);
  void finish();
  void fail(int code, std::string message);

  Scenario sc_;
  ControllerConfig cfg_;
  ControllerPorts io_;
  int n_;
  Controller ctrl_;
  std::mt19937_64 rng_;
  SampleFilter state_filter_, memory_filter_;
  SoleWriter plant_{"plant"};

  Phase phase_ = Phase::Idle;
  bool pending_ = false;
  int exit_code_ = 0;
  std::string message_;

  // resume
  TimePoint t_start_{}, deadline_{}, last_request_{}, t_request_{}, restore_deadline_{};
  std::chrono::milliseconds request_wait_{};  // until the next repeat of the request
  std::uint64_t request_id_ = 0;
  ResumeRequest request_;
  std::optional<ResumeReply> reply_;
  std::deque<LearningChunk> early_restore_;  // restore chunks that came before the reply (bounded)
  std::string restore_malformed_;            // why the last malformed one before the reply was
  protocol::ChunkAssembler assembler_;
  std::optional<int> first_;
  int last_ = 0;

  // trials
  int k_ = -1;
  std::uint32_t attempt_ = 0;
  TimePoint t_trial_{}, last_progress_{}, wait_since_{}, next_wait_log_{}, not_before_{};
  bool waited_ = false;
  long restarts_ = 0;
  double wall_ = 0;
  LearningTrajectory prev_;
  bool has_prev_ = false;
  std::map<std::string, long> foreign_runs_;
  long implausible_ = 0;
  std::vector<TrackingError> trace_;

  // commit
  IterationSummary summary_;
  std::vector<LearningChunk> chunks_;
  std::uint64_t checksum_ = 0;
  TimePoint t_commit_{}, commit_sent_{};
  const Handshakes* handshakes_ = nullptr;
  bool new_participant_ = false;
  int state_writers_ = 0;                      // io_.state.matched() at the last look in a trial
  std::optional<TimePoint> new_plant_at_;      // a plant state writer matched during the trial
  int chunk_readers_ = 0;                      // io_.chunks.matched() at the last look
  std::optional<TimePoint> memory_joined_at_;  // a chunk reader matched since the trial started

  std::vector<IterationFigures> results_;
};

}  // namespace fjm::nodes
