#include "fjm/nodes/memory_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "fjm/core/learning_trajectory.hpp"
#include "fjm/store/run_recorder.hpp"
#include "fjm/scenario_io/scenario_io.hpp"
#include "internal.hpp"

namespace fjm::nodes {

namespace fp = fjm::protocol;
using detail::ms_between;

namespace {

// Wire strings are bounded (string<256>): keep the message within it.
std::string bounded(std::string s, std::size_t max = 255) {
  if (s.size() > max) s.resize(max);
  return s;
}

// Wall-clock duration of a store call, for the logs only (the node's logic uses `now`).
struct Stopwatch {
  Clock::time_point t0 = Clock::now();
  double ms() const { return ms_between(t0, Clock::now()); }
};

std::string it_str(int k) { return "iteration " + std::to_string(k); }

// Runs a handler; a store failure (or any other exception) is logged, never thrown.
template <class F>
void guarded(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
  }
}

}  // namespace

MemoryNode::MemoryNode(LearningStore& store, Outbox<ResumeReply>& reply,
                       Outbox<LearningChunk>& restore, Outbox<LearningCommitted>& committed,
                       Options options)
    : store_(store), reply_(reply), restore_(restore), committed_(committed), options_(options) {}

// ---- state ------------------------------------------------------------------------------------

MemoryNode::RunState* MemoryNode::lookup(const std::string& run_id) {
  if (auto it = runs_.find(run_id); it != runs_.end()) return &it->second;
  if (unknown_.count(run_id)) return nullptr;
  auto info = store_.find_run(run_id);
  if (!info) {
    // Remembered to spare the store a query per sample; a flood of made-up run ids only clears
    // the set now and then.
    if (unknown_.size() >= std::max<std::size_t>(options_.max_unknown, 1)) unknown_.clear();
    unknown_.insert(run_id);
    return nullptr;
  }
  RunState st{std::move(*info), store_.last_committed(run_id)};
  return &runs_.emplace(run_id, std::move(st)).first->second;
}

bool MemoryNode::in_window(const RunState& run, int k) const {
  return k >= 0 && k >= run.last && k - 1 - options_.window <= run.last;
}

MemoryNode::Pending* MemoryNode::pending(const std::string& run_id, int k, const RunState& run,
                                         TimePoint now) {
  if (!in_window(run, k)) return nullptr;
  auto it = pending_.find(Key{run_id, k});
  if (it == pending_.end()) {
    while (!pending_.empty() && pending_.size() >= std::max<std::size_t>(options_.max_pending, 1)) {
      auto oldest = pending_.begin();
      for (auto j = pending_.begin(); j != pending_.end(); ++j)
        if (j->second.last_sample < oldest->second.last_sample) oldest = j;
      drop(oldest->first, false);
    }
    it = pending_.emplace(Key{run_id, k}, Pending{}).first;
  }
  it->second.last_sample = now;
  return &it->second;
}

MemoryNode::Pending* MemoryNode::buffer_for(const std::string& run_id, int k, const RunState& run,
                                            TimePoint now, const std::string& what) {
  Pending* p = pending(run_id, k, run, now);
  if (!p)
    filter_.reject(Reject::OutOfRange, run_id,
                   what + " (last committed " + std::to_string(run.last) + "; rejected)",
                   spdlog::level::warn);
  return p;
}

// An iteration that will not complete (no sample for pending_expiry, or room for a newer one):
// its buffer is freed, counted, the first one logged (the others at debug level).
void MemoryNode::drop(const Key& key, bool expired) {
  auto it = pending_.find(key);
  if (it == pending_.end()) return;
  const Pending& p = it->second;
  const long dropped = ++(expired ? totals_.expired : totals_.evicted);
  const auto level = dropped == 1 ? spdlog::level::warn : spdlog::level::debug;
  spdlog::log(level,
              "run '{}' iteration {}: dropped what was buffered of it ({}; {} learning samples, "
              "{} trace rows, {}){}",
              key.first, key.second,
              expired ? "no sample for " + std::to_string(options_.pending_expiry.count()) + " ms"
                      : "room for a newer iteration, at most " +
                            std::to_string(options_.max_pending) + " buffered",
              p.has_chunks ? p.chunks.received() : 0, p.traces.size(),
              p.summary ? "a summary" : "no summary",
              dropped == 1 ? " [further ones at debug level]" : "");
  erase_pending(key);
}

void MemoryNode::expire(TimePoint now) {
  if (options_.pending_expiry.count() <= 0) return;
  std::vector<Key> old;
  for (const auto& [key, p] : pending_)
    if (now - p.last_sample >= options_.pending_expiry) old.push_back(key);
  for (const auto& key : old) drop(key, true);
}

void MemoryNode::erase_pending(const Key& key) {
  pending_.erase(key);
  waiting_.erase(key);
}

void MemoryNode::drop_pending(const std::string& run_id) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->first.first == run_id) {
      waiting_.erase(it->first);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

void MemoryNode::publish_committed(const std::string& run_id, int k, std::size_t samples,
                                   std::uint64_t checksum, bool ok, const std::string& message) {
  LearningCommitted c;
  c.run_id(run_id);
  c.iteration(k);
  c.samples(static_cast<int32_t>(samples));
  c.checksum(checksum);
  c.ok(ok);
  c.message(bounded(message));
  if (!committed_.publish(c))
    spdlog::error("could not publish learning_committed of run '{}' iteration {}", run_id, k);
}

// A sample that will never let iteration k complete: tell the controller instead of letting it
// wait for a commit that cannot come.
void MemoryNode::fail_iteration(const std::string& run_id, int k, const std::string& message) {
  spdlog::error("run '{}' iteration {}: {}", run_id, k, message);
  erase_pending(Key{run_id, k});
  ++totals_.failed;
  publish_committed(run_id, k, 0, 0, false, message);
}

// ---- resume requests --------------------------------------------------------------------------

void MemoryNode::handle(const ResumeRequest& req, TimePoint now) {
  request_wall_ = Clock::now();
  guarded([&] { resume(req, now); });
}

void MemoryNode::resume(const ResumeRequest& req, TimePoint now) {
  ++totals_.requests;
  const std::string id = fp::str(req.run_id());
  const std::string hash = req.scenario_hash().to_string();
  spdlog::info("resume request for run '{}' (request {}, scenario {}{})", id, req.request_id(),
               hash, req.new_run() ? ", new run" : "");
  if (answered_again(req, id, now)) return;

  ResumeReply reply;
  reply.run_id(id);
  reply.request_id(req.request_id());
  reply.next_iteration(0);
  reply.last_iteration(-1);
  reply.n_ticks(0);
  if (id.empty()) return refuse(reply, "empty run id", now);

  // A (re)started controller: whatever was buffered for this run belongs to a dead one.
  drop_pending(id);
  RunState* run = lookup(id);
  if (run && run->info.archived_from) {
    return refuse(reply,
                  "run '" + id + "' is the archived history of '" + *run->info.archived_from +
                      "'; it is not resumed",
                  now);
  }
  if (!run || req.new_run()) return start_run(req, run != nullptr, reply, now);
  resume_run(*run, hash, reply, now);
}

bool MemoryNode::answered_again(const ResumeRequest& req, const std::string& id, TimePoint now) {
  if (req.request_id() == 0) return false;
  auto it = answered_.find(id);
  if (it == answered_.end() || it->second.request_id() != req.request_id()) return false;
  for (const auto& h : held_) {
    if (!h.reply_sent && fp::str(h.reply.run_id()) == id &&
        h.reply.request_id() == req.request_id()) {
      spdlog::info("run '{}': request {} seen before, its answer waits for a reader", id,
                   req.request_id());
      return true;
    }
  }
  spdlog::info("run '{}': request {} seen before, answering it again", id, req.request_id());
  send_reply(it->second, now);
  return true;
}

void MemoryNode::refuse(ResumeReply reply, const std::string& why, TimePoint now) {
  const std::string id = fp::str(reply.run_id());
  spdlog::warn("run '{}' refused: {}", id, why);
  reply.status(RESUME_REFUSED);
  reply.message(bounded(why));
  remember_and_send(id, reply, now);
}

void MemoryNode::start_run(const ResumeRequest& req, bool stored, ResumeReply reply,
                           TimePoint now) {
  const std::string id = fp::str(req.run_id());
  const std::string hash = req.scenario_hash().to_string();
  // A new run (or a run started afresh): the scenario text must be valid and match its hash
  // before anything is archived or created.
  Scenario sc;
  try {
    sc = parse_scenario(req.scenario_yaml(), "<resume request>");
  } catch (const std::exception& e) {
    return refuse(reply, e.what(), now);
  }
  const std::string text_hash = scenario_hash_hex(sc);
  if (text_hash != hash) {
    return refuse(reply,
                  "scenario text and hash disagree (the text hashes to " + text_hash +
                      ", the request says " + hash + ")",
                  now);
  }
  std::string archived_note;
  if (stored) {
    const Stopwatch sw;
    const std::string new_id = store_.archive_run(id);
    runs_.erase(id);
    archived_note = "previous history archived as " + new_id;
    spdlog::info("run '{}': {} ({:.1f} ms)", id, archived_note, sw.ms());
  }
  const RunInfo info = create_run(id, sc, req.scenario_yaml(), hash);
  reply.status(RESUME_NEW_RUN);
  reply.n_ticks(info.n_ticks);
  reply.message(bounded(archived_note.empty() ? "new run" : archived_note));
  remember_and_send(id, reply, now);
}

RunInfo MemoryNode::create_run(const std::string& id, const Scenario& sc,
                               const std::string& yaml, const std::string& hash) {
  RunInfo info;
  info.run_id = id;
  info.scenario_name = sc.name;
  info.method = fjm::to_string(sc.controller.method);
  info.scenario_yaml = yaml;
  info.scenario_hash = hash;
  info.n_ticks = sc.timing.ticks();
  info.dt = sc.timing.dt;
  info.iterations_planned = sc.timing.iterations;
  store_.create_run(info);
  unknown_.erase(id);
  auto stored = store_.find_run(id);
  if (!stored) throw std::runtime_error("run '" + id + "' is not in the store after its creation");
  runs_[id] = RunState{std::move(*stored), -1};
  spdlog::info("run '{}' created: scenario '{}' ({}, {}), n = {}, dt = {}, {} iterations", id,
               info.scenario_name, info.method, hash, info.n_ticks, info.dt,
               info.iterations_planned);
  return info;
}

void MemoryNode::resume_run(RunState& run, const std::string& hash, ResumeReply reply,
                            TimePoint now) {
  const std::string id = fp::str(reply.run_id());
  if (run.info.scenario_hash != hash) {
    return refuse(reply,
                  "run '" + id + "' was stored with scenario " + run.info.scenario_hash + " (" +
                      run.info.scenario_name + "), not " + hash +
                      "; use --new-run or another --run-id",
                  now);
  }
  run.last = store_.last_committed(id);
  // The stored trajectory the next iteration learns from: the last committed one, or with
  // controller.on_abort: last_completed the last committed one that did not abort (-1: none,
  // from zero). last_iteration names it (the restore chunks carry it); next_iteration is always
  // last committed + 1.
  ControllerParams stored;
  try {
    stored = parse_scenario(run.info.scenario_yaml, "<stored scenario>").controller;
  } catch (const std::exception& e) {
    return refuse(reply, "run '" + id + "': its stored scenario cannot be read: " + e.what(), now);
  }
  const int source = restore_source(store_, id, run.last, stored);
  reply.status(RESUME_RESUME);
  reply.last_iteration(source);
  reply.next_iteration(run.last + 1);
  reply.n_ticks(run.info.n_ticks);
  std::string msg = run.last >= 0 ? "resuming after iteration " + std::to_string(run.last)
                                  : "resuming: no iteration committed yet";
  if (source != run.last)
    msg += source >= 0 ? " (learning from iteration " + std::to_string(source) +
                             ", the last completed: on_abort last_completed)"
                       : " (no iteration completed: learning from zero, on_abort last_completed)";
  reply.message(bounded(msg));
  spdlog::info("run '{}' resumed: last committed iteration {}, next {}", id, run.last,
               run.last + 1);
  remember_and_send(id, reply, now);
}

void MemoryNode::remember_and_send(const std::string& id, const ResumeReply& reply,
                                   TimePoint now) {
  if (reply.request_id() != 0) {
    if (!answered_.count(id) && answered_.size() >= std::max<std::size_t>(options_.max_answered, 1))
      answered_.erase(answered_.begin());  // a flood of run ids: forget one (it is asked again)
    answered_[id] = reply;
  }
  send_reply(reply, now);
}

// The reply, then (RESUME with a committed iteration) the stored learning trajectory of the last
// committed iteration as restore chunks. The trajectory is read now, so that a RESUME is never
// sent without it: if it cannot be read, the reply becomes REFUSED. Both are held for their
// readers (flush_held).
void MemoryNode::send_reply(ResumeReply reply, TimePoint now) {
  const std::string id = fp::str(reply.run_id());
  Held h;
  h.request_wall = request_wall_;
  h.since = now;
  const int last = reply.last_iteration();
  if (reply.status() == RESUME_RESUME && last >= 0) {
    const Stopwatch sw;
    try {
      RunState* run = lookup(id);
      if (!run) throw std::runtime_error("the run is gone");
      h.chunks = fp::to_chunks(id, store_.load_learning(id, last, run->info.dt));
    } catch (const std::exception& e) {
      // Never answer RESUME without the trajectory that must follow it.
      reply.status(RESUME_REFUSED);
      reply.message(
          bounded("cannot restore iteration " + std::to_string(last) + ": " + e.what()));
      spdlog::error("run '{}' refused: {}", id, reply.message().to_string());
      answered_.erase(id);
      h.chunks.clear();
    }
    h.load_ms = sw.ms();
  }
  h.reply = std::move(reply);
  held_.push_back(std::move(h));
  flush_held(now, false);
  if (held_.size() > std::max<std::size_t>(options_.max_held, 1)) {
    spdlog::warn("{} replies held for their readers: sending them without waiting", held_.size());
    flush_held(now, true);
  }
}

// Sends the held replies in request order: each when its reader is matched, or match_wait passed
// (force: now, at shutdown); then its restore chunks, the same way.
void MemoryNode::flush_held(TimePoint now, bool force) {
  const auto wait_s = std::chrono::duration<double>(options_.match_wait).count();
  while (!held_.empty()) {
    Held& h = held_.front();
    const std::string id = fp::str(h.reply.run_id());
    if (!h.reply_sent) {
      if (reply_.matched() <= 0) {
        if (!force && now < h.since + options_.match_wait) return;
        if (force)
          spdlog::warn("run '{}': no reader of {} matched; replying anyway (shutdown)", id,
                       TOPIC_RESUME_REPLY);
        else
          spdlog::warn("run '{}': no reader of {} matched after {:g} s; replying anyway", id,
                       TOPIC_RESUME_REPLY, wait_s);
      }
      if (!reply_.publish(h.reply))
        spdlog::error("run '{}': could not publish the resume reply", id);
      h.reply_sent = true;
      h.since = now;
    }
    if (!h.chunks.empty()) {
      if (restore_.matched() <= 0) {
        if (!force && now < h.since + options_.match_wait) return;
        if (force)
          spdlog::warn("run '{}': no reader of {} matched; publishing anyway (shutdown)", id,
                       TOPIC_LEARNING_RESTORE);
        else
          spdlog::warn("run '{}': no reader of {} matched after {:g} s; publishing anyway", id,
                       TOPIC_LEARNING_RESTORE, wait_s);
      }
      const Stopwatch sw;
      for (const auto& c : h.chunks) {
        if (!restore_.publish(c))
          spdlog::error("run '{}': could not publish restore chunk at tick {}", id,
                        c.first_tick());
      }
      const double publish_ms = sw.ms();
      spdlog::info(
          "run '{}': restored iteration {} ({} samples, {} chunks): db read {:.1f} ms, publish "
          "{:.1f} ms, request to last chunk {:.1f} ms",
          id, h.reply.last_iteration(), h.chunks.front().total_ticks(), h.chunks.size(),
          h.load_ms, publish_ms, ms_between(h.request_wall, Clock::now()));
    }
    held_.pop_front();
  }
}

// ---- iteration data ---------------------------------------------------------------------------

void MemoryNode::handle(const IterationSummary& s, TimePoint now) {
  guarded([&] {
    const std::string id = fp::str(s.run_id());
    const int k = s.iteration();
    RunState* run = lookup(id);
    if (!run) return filter_.reject(Reject::UnknownRun, id, "summary, " + it_str(k),
                                    spdlog::level::warn);
    if (k < 0)
      return filter_.reject(Reject::OutOfRange, id, "summary of iteration " + std::to_string(k),
                            spdlog::level::warn);
    if (k <= run->last) {
      // Transient local: a (re)started memory receives the summaries of committed iterations.
      return filter_.reject(Reject::Committed, id, "summary, " + it_str(k));
    }
    // A malformed sample is rejected and counted; it fails no iteration (anyone can write one).
    if (!fp::all_finite(s))
      return filter_.reject(Reject::NonFinite, id,
                            "summary of iteration " + std::to_string(k) +
                                " has non-finite numbers (rejected)",
                            spdlog::level::err);
    Pending* p = buffer_for(id, k, *run, now, "summary, " + it_str(k));
    if (!p) return;
    p->summary = s;
    spdlog::debug("run '{}' iteration {}: summary (J = {})", id, k, s.J());
    try_complete(id, k, now, false);
  });
}

void MemoryNode::handle(const LearningChunk& c, TimePoint now) {
  guarded([&] {
    const std::string id = fp::str(c.run_id());
    const int k = c.iteration();
    RunState* run = lookup(id);
    if (!run)
      return filter_.reject(Reject::UnknownRun, id, "learning chunk, " + it_str(k),
                            spdlog::level::warn);
    if (k < 0)
      return filter_.reject(Reject::OutOfRange, id,
                            "learning chunk of iteration " + std::to_string(k),
                            spdlog::level::warn);
    if (k < run->last)
      return filter_.reject(Reject::Committed, id, "learning chunk, " + it_str(k),
                            spdlog::level::info);
    // Every field checked before anything is buffered or allocated; a malformed chunk fails no
    // iteration (it may come from anyone on the domain) and drops nothing buffered.
    if (std::string why = fp::check_chunk(c, run->info.n_ticks + 1); !why.empty())
      return filter_.reject(Reject::Malformed, id,
                            "learning chunk, " + it_str(k) + ", tick " +
                                std::to_string(c.first_tick()) + ": " + why + " (rejected)",
                            spdlog::level::err);
    Pending* p = buffer_for(id, k, *run, now, "learning chunk, " + it_str(k));
    if (!p) return;
    if (!p->has_chunks) {
      p->chunks = fp::ChunkAssembler(id, k, run->info.n_ticks);
      p->has_chunks = true;
    }
    std::string why;
    switch (p->chunks.add(c, &why)) {
      case fp::ChunkAssembler::Added::Ok:
        break;
      case fp::ChunkAssembler::Added::Duplicate:
        return filter_.reject(Reject::Duplicate, id,
                              "learning chunk, " + it_str(k) + ", tick " +
                                  std::to_string(c.first_tick()),
                              spdlog::level::info);
      case fp::ChunkAssembler::Added::Foreign:  // cannot happen: keyed by (run, iteration)
      case fp::ChunkAssembler::Added::Invalid:  // cannot happen: checked above
        return filter_.reject(Reject::Malformed, id,
                              "learning chunk, " + it_str(k) + ": " + why + " (rejected)",
                              spdlog::level::err);
    }
    try_complete(id, k, now, false);
  });
}

void MemoryNode::handle(const TrackingError& e, TimePoint now) {
  guarded([&] {
    const std::string id = fp::str(e.run_id());
    const int k = e.iteration();
    RunState* run = lookup(id);
    if (!run) return filter_.reject(Reject::UnknownRun, id, "tracking error", spdlog::level::info);
    const std::string where = it_str(k) + ", tick " + std::to_string(e.tick());
    if (k <= run->last)
      return filter_.reject(Reject::Committed, id, "tracking error, " + where,
                            spdlog::level::info);
    if (e.tick() < 0 || e.tick() > run->info.n_ticks)
      return filter_.reject(Reject::OutOfRange, id, "tracking error, " + where + " (rejected)",
                            spdlog::level::err);
    if (!std::isfinite(e.t()))
      return filter_.reject(Reject::NonFinite, id,
                            "tracking error, " + where + ": time not finite (rejected)",
                            spdlog::level::err);
    Pending* p = buffer_for(id, k, *run, now, "tracking error, " + where);
    if (!p) return;
    if (!p->traces.empty() && e.tick() <= p->traces.back().tick) {
      // The controller restarted this iteration: the buffered trace belongs to the dead attempt.
      // (Only the trace: the summary and the learning samples of a restarted iteration are the
      // same numbers, and they may already be here from the new attempt, since topics are not
      // ordered with respect to each other.)
      spdlog::info(
          "run '{}' iteration {}: tracking error restarts at tick {} (after {}): the iteration "
          "was restarted, dropping the {} trace rows buffered of it",
          id, k, e.tick(), p->traces.back().tick, p->traces.size());
      p->traces.clear();
    }
    p->traces.push_back(fp::from_tracking_error(e));
    p->last_trace = now;
    // Waiting for this trace tail, or (headless) for the resend of the whole trace.
    if (p->ready_since || p->headless) try_complete(id, k, now, false);
  });
}

// ---- the commit gate --------------------------------------------------------------------------

TimePoint MemoryNode::deadline_of(const Pending& p) const {
  return std::max(*p.ready_since, p.last_trace) + options_.trace_grace;
}

// Commits (or confirms) iteration k of run `id` once it is complete. force: do not wait for the
// trace tail any longer (shutdown).
void MemoryNode::try_complete(const std::string& id, int k, TimePoint now, bool force) {
  RunState* run = lookup(id);
  auto it = pending_.find(Key{id, k});
  if (!run || it == pending_.end()) {
    waiting_.erase(Key{id, k});
    return;
  }
  Pending& p = it->second;
  if (!p.has_chunks || !p.chunks.complete()) return;
  if (k <= run->last) return confirm_resend(id, k, p);
  if (!p.summary) return;
  if (k > run->last + 1) {
    fail_iteration(id, k,
                   "iteration " + std::to_string(k) + " arrives before " +
                       std::to_string(k - 1) + " is committed");
    return;
  }

  // A trace without its first rows (this memory started, or was stopped, in the middle of the
  // trial: the samples before it matched went nowhere) is never committed, not even at shutdown:
  // no answer, so the controller resends the iteration after its commit timeout, trace first
  // (tick 0 then restarts the buffered trace), and the iteration is stored whole.
  if (!p.traces.empty() && p.traces.front().tick > 0) {
    if (!p.headless)
      spdlog::warn("run '{}' iteration {}: its trace starts at tick {} (the rows before were not "
                   "received): not committed; waiting for the controller's resend",
                   id, k, p.traces.front().tick);
    p.headless = true;
    return;
  }
  p.headless = false;
  if (waits_for_trace_tail(id, k, p, run->info.n_ticks, now, force)) return;
  commit(id, k, *run, p);
}

// A resend after a controller restart: confirmed against what is stored, never rewritten.
void MemoryNode::confirm_resend(const std::string& id, int k, Pending& p) {
  const auto& lt = p.chunks.trajectory();
  const std::uint64_t sum = fjm::checksum(lt);
  const auto stored = store_.stored_checksum(id, k);
  const bool ok = stored && *stored == sum;
  const std::string msg =
      ok ? "iteration " + std::to_string(k) + " was already committed (same checksum)"
         : "iteration " + std::to_string(k) + " was already committed with checksum " +
               fjm::checksum_hex(stored.value_or(0)) + ", the resend has " +
               fjm::checksum_hex(sum) + ": kept the stored one";
  spdlog::log(ok ? spdlog::level::info : spdlog::level::err, "run '{}': {}", id, msg);
  ++totals_.resends;
  publish_committed(id, k, lt.samples(), sum, ok, msg);
  erase_pending(Key{id, k});
}

bool MemoryNode::waits_for_trace_tail(const std::string& id, int k, Pending& p, int n_ticks,
                                      TimePoint now, bool force) {
  // The trace is complete with its final tick (n, or the abort tick); samples of one writer
  // arrive in order. Without it, wait a little for a tail still on its way.
  const int final_tick = p.summary->abort_tick() >= 0 ? p.summary->abort_tick() : n_ticks;
  if (!p.traces.empty() && p.traces.back().tick >= final_tick) return false;
  if (!force && options_.trace_grace.count() > 0) {
    if (!p.ready_since) {
      p.ready_since = now;
      spdlog::debug("run '{}' iteration {}: complete, waiting up to {} ms for the trace tail "
                    "({} rows, last tick {}, final tick {})",
                    id, k, options_.trace_grace.count(), p.traces.size(),
                    p.traces.empty() ? -1 : p.traces.back().tick, final_tick);
    }
    if (now < deadline_of(p)) {
      waiting_.insert(Key{id, k});
      return true;
    }
  }
  spdlog::debug("run '{}' iteration {}: committing with a trace of {} rows (final tick {} not "
                "received)",
                id, k, p.traces.size(), final_tick);
  return false;
}

void MemoryNode::commit(const std::string& id, int k, RunState& run, Pending& p) {
  const IterationSummary summary = *p.summary;
  LearningTrajectory lt = p.chunks.take();
  std::vector<TraceRow> traces = std::move(p.traces);
  erase_pending(Key{id, k});
  const std::uint64_t sum = fjm::checksum(lt);
  double secs = 0;
  try {
    secs = store_.commit_iteration(id, fp::from_summary(summary), lt, traces,
                                   summary.wall_time_s());
  } catch (const std::exception& e) {
    fail_iteration(id, k, std::string("commit failed: ") + e.what());
    return;
  }
  run.last = k;
  ++totals_.commits;
  publish_committed(id, k, lt.samples(), sum, true, "committed");
  spdlog::info(
      "run '{}' iteration {} committed: {} learning samples, {} trace rows, commit {:.1f} ms "
      "(J = {:.6g}, checksum {})",
      id, k, lt.samples(), traces.size(), secs * 1e3, summary.J(), fjm::checksum_hex(sum));
  // The WAL goes back into the file now, after the controller has its confirmation.
  spdlog::debug("checkpoint {:.1f} ms", store_.checkpoint() * 1e3);
}

// ---- time -------------------------------------------------------------------------------------

void MemoryNode::on_timer(TimePoint now) {
  guarded([&] { expire(now); });
  guarded([&] {
    const std::set<Key> due = waiting_;
    for (const auto& key : due) {
      auto it = pending_.find(key);
      if (it == pending_.end() || !it->second.ready_since || now >= deadline_of(it->second))
        try_complete(key.first, key.second, now, false);
    }
  });
  guarded([&] { flush_held(now, false); });
}

std::optional<TimePoint> MemoryNode::next_deadline() const {
  std::optional<TimePoint> t;
  auto earliest = [&](TimePoint d) {
    if (!t || d < *t) t = d;
  };
  for (const auto& key : waiting_) {
    auto it = pending_.find(key);
    if (it != pending_.end() && it->second.ready_since) earliest(deadline_of(it->second));
  }
  if (!held_.empty()) earliest(held_.front().since + options_.match_wait);
  if (options_.pending_expiry.count() > 0)
    for (const auto& [key, p] : pending_) earliest(p.last_sample + options_.pending_expiry);
  return t;
}

void MemoryNode::finish(TimePoint now) {
  guarded([&] {
    const std::set<Key> due = waiting_;
    for (const auto& key : due) try_complete(key.first, key.second, now, true);
  });
  guarded([&] { flush_held(now, true); });
}

std::vector<std::string> MemoryNode::totals_lines() const {
  std::vector<std::string> out;
  out.push_back("totals: " + std::to_string(totals_.commits) + " iterations committed, " +
                std::to_string(totals_.resends) + " resends confirmed, " +
                std::to_string(totals_.requests) + " resume requests" +
                (totals_.failed ? ", " + std::to_string(totals_.failed) + " iterations failed"
                                : std::string()) +
                (totals_.expired ? ", " + std::to_string(totals_.expired) +
                                       " buffered iterations expired"
                                 : std::string()) +
                (totals_.evicted ? ", " + std::to_string(totals_.evicted) +
                                       " buffered iterations dropped for newer ones"
                                 : std::string()));
  if (filter_.total() == 0)
    out.push_back("totals: no sample ignored or rejected");
  else
    out.push_back("totals: ignored samples: " + filter_.summary());
  return out;
}

}  // namespace fjm::nodes
