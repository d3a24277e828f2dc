// fjm::nodes::MemoryNode: the learning memory's logic (fjm-memory) as a plain class fed by
// events. No DDS, no threads, no sleeping, no waiting: the owner (services/memory/main.cpp, or a
// unit test) hands it the samples and the current time, one call at a time, and it answers
// through the port (fjm/nodes/port.hpp). It owns no store: it is given one.
//
// What it does:
//  - ResumeRequest: a new run (scenario text parsed and its hash checked before anything is
//    archived or created; new_run archives the old history), a resume (same scenario hash; the
//    reply is followed by the last committed iteration's learning trajectory as restore chunks;
//    a RESUME whose trajectory cannot be loaded becomes REFUSED), or a refusal (empty id,
//    archived run, hash mismatch, bad text, text and hash disagree). A request id seen before
//    for the run is answered again without acting twice (and not queued twice while its first
//    answer still waits for a reader).
//  - IterationSummary, LearningChunk, TrackingError: buffered per (run, iteration); iteration k
//    is committed when its summary and all n + 1 learning samples are here and k = last + 1, and
//    its trace is complete (ends with its final tick: n, or the abort tick) or the trace grace
//    passed since the iteration became complete (or its last trace sample). A resend of a
//    committed iteration is confirmed against the stored checksum, never rewritten; k > last + 1
//    fails. Every outcome is published on LearningCommitted (ok or not); the WAL is
//    checkpointed after the confirmation.
//  - Replies are deferred, never waited for: a reply (and its restore chunks) is held until the
//    reply (restore) outbox reports a matched reader, or `match_wait` passed; on_timer sends it.
//  - Every ignored or rejected sample goes through the one SampleFilter (counted per reason). A
//    malformed sample (a chunk whose fields do not fit the run, non-finite numbers) is rejected
//    and counted, and fails nothing: anyone on the domain can write one, and the controller
//    would take a failure of its iteration as the end of the run.
//  - Bounded: a sample buffers its iteration k only for k in [last, last + 1 + window] (last:
//    a resend of the last committed iteration, confirmed against the store), at most
//    max_pending iterations over every run (a new one drops the least recently fed), each
//    dropped after pending_expiry without a new sample; dropped iterations are counted (Totals)
//    and the first one logged. Run ids that are not in the store are remembered (as unknown) up
//    to max_unknown, request answers up to max_answered runs, held replies up to max_held.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fjm.h"
#include "fjm/core/scenario.hpp"
#include "fjm/nodes/port.hpp"
#include "fjm/nodes/sample_filter.hpp"
#include "fjm/protocol/protocol.hpp"
#include "fjm/store/store.hpp"

namespace fjm::nodes {

class MemoryNode {
 public:
  struct Options {
    // How long a complete iteration waits for the tail of its tracking-error trace when the
    // trace's final tick has not arrived (topics are not ordered with respect to each other),
    // counted from the completion or the last trace sample. 0: never waits.
    std::chrono::milliseconds trace_grace{200};
    // How long a reply (or its restore chunks) is held for a matched reader before it is sent
    // anyway (the requester's readers may be discovered a little after its request arrived).
    std::chrono::milliseconds match_wait{std::chrono::seconds(10)};
    // Buffers of iterations that never complete: see the header comment.
    int window = 4;
    std::size_t max_pending = 16;
    std::chrono::milliseconds pending_expiry{std::chrono::seconds(120)};
    std::size_t max_unknown = 256;
    std::size_t max_answered = 1024;
    std::size_t max_held = 64;
  };

  struct Totals {
    long commits = 0;   // iterations committed
    long resends = 0;   // resends of committed iterations answered (ok or not)
    long requests = 0;  // resume requests handled
    long failed = 0;    // iterations answered with ok = false (resends excluded)
    long expired = 0;   // buffered iterations dropped after pending_expiry without a sample
    long evicted = 0;   // buffered iterations dropped for a new one (max_pending)
  };

  MemoryNode(LearningStore& store, Outbox<ResumeReply>& reply, Outbox<LearningChunk>& restore,
             Outbox<LearningCommitted>& committed, Options options);
  MemoryNode(LearningStore& store, Outbox<ResumeReply>& reply, Outbox<LearningChunk>& restore,
             Outbox<LearningCommitted>& committed)
      : MemoryNode(store, reply, restore, committed, Options{}) {}

  // Store failures inside a handler are logged, never thrown (a bad sample must not end the
  // service); the node stays consistent with the store.
  void handle(const ResumeRequest& request, TimePoint now);
  void handle(const IterationSummary& summary, TimePoint now);
  void handle(const LearningChunk& chunk, TimePoint now);
  void handle(const TrackingError& error, TimePoint now);

  // Commits the iterations whose trace grace passed, sends the held replies whose reader is
  // matched (or whose match_wait passed). Cheap: call it after every event and at
  // next_deadline().
  void on_timer(TimePoint now);
  // The earliest time on_timer has something to do without a new event (a trace-grace deadline,
  // the end of a held reply's match_wait); nullopt: nothing is waiting. A held reply is also
  // sent as soon as its reader matches: the owner calls on_timer when a match changes.
  std::optional<TimePoint> next_deadline() const;
  // Something is held for a matched reader (the owner may wake on_timer on match changes).
  bool holding_replies() const { return !held_.empty(); }

  // Shutdown: commits every complete iteration still waiting for its trace tail, and sends the
  // held replies without waiting for their reader any longer.
  void finish(TimePoint now);

  const Totals& totals() const { return totals_; }
  const SampleFilter& filter() const { return filter_; }
  // The lines of the exit log: "totals: ..." (commits, resends, requests; ignored samples).
  std::vector<std::string> totals_lines() const;
  // Iterations buffered, and those of them complete and waiting for their trace tail.
  std::size_t pending() const { return pending_.size(); }
  std::size_t waiting() const { return waiting_.size(); }

 private:
  struct RunState {
    RunInfo info;
    int last = -1;  // last committed iteration (0..last all present)
  };
  struct Pending {
    std::optional<IterationSummary> summary;
    protocol::ChunkAssembler chunks;
    std::vector<TraceRow> traces;
    std::optional<TimePoint> ready_since;  // complete, waiting for the trace tail
    TimePoint last_trace{};
    TimePoint last_sample{};  // any sample of it (the expiry)
    bool has_chunks = false;  // `chunks` is allocated at the first learning chunk
    bool headless = false;    // complete, but its trace lacks its first rows: waits for a resend
  };
  // A reply waiting for its reader, then its restore chunks waiting for theirs.
  struct Held {
    ResumeReply reply;
    std::vector<LearningChunk> chunks;  // the restore (RESUME with a committed iteration)
    Clock::time_point request_wall;     // when the request came in (wall clock, for the log)
    TimePoint since;                    // held since (reply, then restore)
    bool reply_sent = false;
    double load_ms = 0;                 // the store read of the restored trajectory
  };
  using Key = std::pair<std::string, int>;

  RunState* lookup(const std::string& run_id);
  // The buffer of iteration k (created if needed); nullptr if k is outside the window.
  Pending* pending(const std::string& run_id, int k, const RunState& run, TimePoint now);
  // pending(), or nullptr with the sample described by `what` ("summary, iteration 3")
  // rejected as out of the window (counted).
  Pending* buffer_for(const std::string& run_id, int k, const RunState& run, TimePoint now,
                      const std::string& what);
  bool in_window(const RunState& run, int k) const;
  void drop(const Key& key, bool expired);
  void expire(TimePoint now);
  void erase_pending(const Key& key);
  void drop_pending(const std::string& run_id);
  void publish_committed(const std::string& run_id, int k, std::size_t samples,
                         std::uint64_t checksum, bool ok, const std::string& message);
  void fail_iteration(const std::string& run_id, int k, const std::string& message);
  void try_complete(const std::string& id, int k, TimePoint now, bool force);
  // try_complete's steps. @pre iteration k's learning chunks are complete.
  // k <= the last committed: the resend's checksum against the stored one, answered.
  void confirm_resend(const std::string& id, int k, Pending& p);
  // @pre p.summary. True (k added to waiting_) while the trace lacks its final tick and the
  // trace grace has not passed (never with force).
  bool waits_for_trace_tail(const std::string& id, int k, Pending& p, int n_ticks, TimePoint now,
                            bool force);
  // Commits k = last + 1 in one store transaction and answers it (ok, or the failure).
  void commit(const std::string& id, int k, RunState& run, Pending& p);
  TimePoint deadline_of(const Pending& p) const;

  void resume(const ResumeRequest& req, TimePoint now);
  // A request id already answered for the run: answers it again (unless that answer still
  // waits for a reader) and returns true; false for a new request.
  bool answered_again(const ResumeRequest& req, const std::string& id, TimePoint now);
  // REFUSED with `why` (bounded), remembered and sent.
  void refuse(ResumeReply reply, const std::string& why, TimePoint now);
  // @pre no archived run of this id. A new run, or (stored) the run's history archived first;
  // NEW_RUN, or REFUSED if the scenario text is invalid or does not hash to the request's hash.
  void start_run(const ResumeRequest& req, bool stored, ResumeReply reply, TimePoint now);
  // @post the run is in the store and in runs_ with nothing committed.
  RunInfo create_run(const std::string& id, const Scenario& sc, const std::string& yaml,
                     const std::string& hash);
  // RESUME of a stored run with the same scenario hash (else REFUSED).
  void resume_run(RunState& run, const std::string& hash, ResumeReply reply, TimePoint now);
  void remember_and_send(const std::string& id, const ResumeReply& reply, TimePoint now);
  void send_reply(ResumeReply reply, TimePoint now);
  void flush_held(TimePoint now, bool force);

  LearningStore& store_;
  Outbox<ResumeReply>& reply_;
  Outbox<LearningChunk>& restore_;
  Outbox<LearningCommitted>& committed_;
  const Options options_;

  std::map<std::string, RunState> runs_;
  std::set<std::string> unknown_;
  std::map<Key, Pending> pending_;
  std::set<Key> waiting_;  // complete iterations waiting for their trace tail
  std::map<std::string, ResumeReply> answered_;
  std::deque<Held> held_;  // replies in request order
  Clock::time_point request_wall_{};  // wall clock at the current request (logs only)
  SampleFilter filter_;
  Totals totals_;
};

}  // namespace fjm::nodes
