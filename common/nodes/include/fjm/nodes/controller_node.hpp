// ControllerNode: the service logic of fjm-controller (the learning controller of the lockstep
// protocol) as a plain class fed by events: no DDS, no thread, no sleeping, no waiting.
//
// Phases (deploy/docs/architecture.md, the lockstep protocol):
//   start(now)      looks for the learning memory (every memory link matched), up to
//                   memory_timeout (then exit 4)
//   resume          ResumeRequest with a random nonzero request id, repeated with the same id
//                   after request_repeat_first, then after twice each wait up to every
//                   request_repeat, until the ResumeReply with that id comes (within
//                   memory_timeout, else exit 4); REFUSED: exit 3; NEW_RUN: iteration 0; RESUME:
//                   the restore chunks of the last committed iteration (a malformed one of that
//                   iteration: exit 5, saying why; a malformed one of another iteration, or
//                   before the reply: rejected and counted; not all of them within another
//                   memory_timeout: exit 5), then iteration last+1
//   trial k         waits for the plant (logged every plant_wait_log), TrialCommand START with a
//                   new random attempt id, then one ControlCommand per PlantState of the current
//                   tick, answered inside on_state (the low-latency path); tracking every
//                   trace_every ticks and the last; no state for plant_timeout: ABORT, and the
//                   iteration starts again (new attempt id, counted in restarts()); M1 abort:
//                   ABORT and the trial ends
//                   A state outside the plausible envelope (|q1|, |q2| <= max_angle,
//                   |q1'|, |q2'| <= max_velocity) is a fault of the sensor or the plant, not of
//                   the law: it is rejected (counted, logged once), the trial is aborted (ABORT)
//                   and the iteration starts again as after a plant timeout; it is never
//                   stored; the next START waits implausible_delay. An initial state outside
//                   the envelope: exit 2 (it could never run).
//                   Plant states of other run ids are counted per run id, the first of each
//                   logged at once; a plant timeout with no state of the attempt says that no
//                   plant answers this run id and names the run ids the plants seen serve.
//                   A plant state writer matched during a trial whose states stopped (a
//                   restarted plant): the same restart new_plant_settle after it matched.
//   commit k        the summary and the learning chunks, published from on_timer (never from
//                   on_state: has_pending_work() tells the owner to call on_timer at once);
//                   LearningCommitted with the same checksum and n+1 samples: the figures go to
//                   the results queue and iteration k+1 starts; !ok or another checksum or
//                   sample count: exit 5; nothing within commit_timeout, or a memory matched
//                   since the trial started (new_memory_settle after it matched): everything is
//                   sent again as soon as a memory is matched (again): the tracking-error trace
//                   of the trial first (the rows it published, kept until the commit), then the
//                   summary and the chunks
//   end             TrialCommand STOP, the final counters line, finished() with exit code 0
//   interrupt(now)  ABORT of an active trial, exit 130
//
// Every ignored sample goes through one SampleFilter per kind of sender (the plant states, the
// memory's samples); the final log line is built from their summaries.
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
  // During a trial: a plant state writer that was not matched at its start (a restarted plant:
  // the dead one stays matched until its lease ends), with no state since it matched and none
  // for new_plant_stall, restarts the iteration new_plant_settle after it matched (the new
  // plant's readers need about one discovery announcement to match this controller's writers),
  // not after plant_timeout. The restarted trial gives the same numbers, so a plant of another
  // robot starting while this one's states pause costs only the restart.
  std::chrono::milliseconds new_plant_settle{300};
  std::chrono::milliseconds new_plant_stall{200};
  std::chrono::milliseconds commit_timeout{5000};
  // While a commit is awaited: a memory reader of the chunks that was not matched when the trial
  // started (a restarted memory, which missed trace rows and waits for a resend; the dead one
  // stays matched until its lease ends) gets the trace and the iteration again this long after it
  // matched (its readers need about one discovery announcement to match this controller's
  // writers), not after commit_timeout.
  std::chrono::milliseconds new_memory_settle{500};
  // The first repeat of an unanswered resume request comes after request_repeat_first, each
  // next one after twice the wait before, up to request_repeat. A restarted controller's first
  // request is often answered to nobody: the memory still sees the dead controller's reply
  // reader matched (until its participant's lease ends) and replies at once, before it matched
  // the new one (volatile: the new reader never gets that reply); a 1 s repeat made that 1 s of
  // every such recovery.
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
  // With a Handshakes port (watch_handshakes): while the memory is looked for, or the plant is
  // waited for (also: a trial that got no state within plant_timeout), a peer's DDS-Security
  // handshake pending this long ends the node with wants_new_participant() (0: never). A Fast
  // DDS 2.9.1 handshake can hang for good (fjm/transport/handshake_watch.hpp); the program then
  // starts again with a new participant and the run resumes from the memory, as after a restart.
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
