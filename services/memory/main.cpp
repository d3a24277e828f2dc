// fjm-memory: the learning memory service. Answers resume requests, collects the iteration
// summaries, learning chunks and tracking errors of every run, commits each complete iteration
// to the SQLite file in one transaction and confirms it on "fjm/learning_committed".
//
// Threads: the DDS listeners only copy samples into a queue; one worker thread owns the store
// and does everything else in arrival order (so a listener never waits, not even for a commit).
//
// An iteration k of a run is committed when its summary and all n + 1 learning samples are here
// and k is the next one (last committed + 1), and its tracking-error trace is complete: the trace
// ends with its final tick (n, or the abort tick), or --trace-grace-ms passed without it (the
// topics are not ordered with respect to each other, so the trace tail can arrive after the
// learning chunks).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include "fjm/app.hpp"
#include "fjm/protocol.hpp"
#include "fjm/scenario_io.hpp"
#include "fjm/store.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"

namespace {

namespace ft = fjm::transport;
namespace fp = fjm::protocol;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Wire strings are bounded (string<256>): keep the message within it.
std::string bounded(std::string s, std::size_t max = 255) {
  if (s.size() > max) s.resize(max);
  return s;
}

using Event =
    std::variant<fjm::ResumeRequest, fjm::IterationSummary, fjm::LearningChunk, fjm::TrackingError>;

class MemoryService {
 public:
  // trace_grace: how long a complete iteration (summary + all learning samples) waits for the
  // tail of its tracking-error trace when the trace's final tick has not arrived (topics are not
  // ordered with respect to each other), counted from the completion or the last trace sample.
  MemoryService(fjm::LearningStore& store, ft::Participant& participant,
                std::chrono::milliseconds trace_grace)
      : store_(store),
        trace_grace_(trace_grace),
        participant_(participant),
        reply_(participant, fjm::TOPIC_RESUME_REPLY, ft::qos_for_topic(fjm::TOPIC_RESUME_REPLY)),
        restore_(participant, fjm::TOPIC_LEARNING_RESTORE,
                 ft::qos_for_topic(fjm::TOPIC_LEARNING_RESTORE)),
        committed_(participant, fjm::TOPIC_LEARNING_COMMITTED,
                   ft::qos_for_topic(fjm::TOPIC_LEARNING_COMMITTED)) {}

  ~MemoryService() { stop(); }

  void start() {
    worker_ = std::thread([this] { run(); });
    auto& p = participant_;
    request_reader_ =
        std::make_unique<ft::Reader<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>>(
            p, fjm::TOPIC_RESUME_REQUEST, ft::qos_for_topic(fjm::TOPIC_RESUME_REQUEST),
            [this](const fjm::ResumeRequest& s) { push(s); });
    summary_reader_ =
        std::make_unique<ft::Reader<fjm::IterationSummary, fjm::IterationSummaryPubSubType>>(
            p, fjm::TOPIC_ITERATION_SUMMARY, ft::qos_for_topic(fjm::TOPIC_ITERATION_SUMMARY),
            [this](const fjm::IterationSummary& s) { push(s); });
    chunk_reader_ =
        std::make_unique<ft::Reader<fjm::LearningChunk, fjm::LearningChunkPubSubType>>(
            p, fjm::TOPIC_LEARNING_CHUNK, ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK),
            [this](const fjm::LearningChunk& s) { push(s); });
    tracking_reader_ =
        std::make_unique<ft::Reader<fjm::TrackingError, fjm::TrackingErrorPubSubType>>(
            p, fjm::TOPIC_TRACKING_ERROR, ft::qos_for_topic(fjm::TOPIC_TRACKING_ERROR),
            [this](const fjm::TrackingError& s) { push(s); });
  }

  // No new samples; the worker finishes what is queued (an in-flight commit included) and ends.
  void stop() {
    request_reader_.reset();
    summary_reader_.reset();
    chunk_reader_.reset();
    tracking_reader_.reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  void log_totals() const {
    spdlog::info("totals: {} iterations committed, {} resends confirmed, {} resume requests",
                 commits_, resends_, requests_);
    if (ignored_.empty()) {
      spdlog::info("totals: no sample ignored or rejected");
    }
    for (const auto& [reason, count] : ignored_) spdlog::info("totals: {} x {}", count, reason);
  }

 private:
  struct RunState {
    fjm::RunInfo info;
    int last = -1;  // last committed iteration (0..last all present)
  };
  struct Pending {
    std::optional<fjm::IterationSummary> summary;
    fp::ChunkAssembler chunks;
    std::vector<fjm::TraceRow> traces;
    std::optional<Clock::time_point> ready_since;  // complete, waiting for the trace tail
    Clock::time_point last_trace{};
  };
  using Key = std::pair<std::string, int>;

  template <class T>
  void push(const T& sample) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.emplace_back(sample);
    }
    cv_.notify_one();
  }

  void run() {
    for (;;) {
      std::optional<Event> ev;
      bool stopping = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        auto ready = [&] { return stopping_ || !queue_.empty(); };
        if (waiting_.empty()) {
          cv_.wait(lock, ready);
        } else {
          cv_.wait_until(lock, next_deadline(), ready);
        }
        if (!queue_.empty()) {
          ev = std::move(queue_.front());
          queue_.pop_front();
        } else {
          stopping = stopping_;
        }
      }
      try {
        if (ev) std::visit([this](auto& s) { handle(s); }, *ev);
        // Complete iterations whose trace tail is overdue (all of them when stopping).
        const std::set<Key> due = waiting_;
        for (const auto& key : due) try_complete(key.first, key.second, stopping);
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
      }
      if (stopping) return;  // drained, and nothing left waiting
    }
  }

  Clock::time_point deadline_of(const Pending& p) const {
    return std::max(*p.ready_since, p.last_trace) + trace_grace_;
  }
  Clock::time_point next_deadline() const {
    auto t = Clock::time_point::max();
    for (const auto& key : waiting_) {
      auto it = pending_.find(key);
      if (it != pending_.end() && it->second.ready_since) t = std::min(t, deadline_of(it->second));
    }
    return t == Clock::time_point::max() ? Clock::now() : t;
  }

  // Counts an ignored / rejected sample; the first of each (reason, run) is logged at `level`,
  // the others at debug.
  void ignore(const std::string& reason, const std::string& run_id, const std::string& detail,
              spdlog::level::level_enum level = spdlog::level::warn) {
    ++ignored_[reason];
    const bool first = warned_.insert(reason + '\n' + run_id).second;
    spdlog::log(first ? level : spdlog::level::debug, "ignored: {} (run '{}'{}{}){}", reason,
                run_id, detail.empty() ? "" : ", ", detail,
                first ? " [further ones at debug level]" : "");
  }

  RunState* lookup(const std::string& run_id) {
    if (auto it = runs_.find(run_id); it != runs_.end()) return &it->second;
    if (unknown_.count(run_id)) return nullptr;
    auto info = store_.find_run(run_id);
    if (!info) {
      unknown_.insert(run_id);
      return nullptr;
    }
    RunState st{std::move(*info), store_.last_committed(run_id)};
    return &runs_.emplace(run_id, std::move(st)).first->second;
  }

  Pending& pending(const std::string& run_id, int k, const RunState& run) {
    auto it = pending_.find(Key{run_id, k});
    if (it == pending_.end()) {
      Pending p;
      p.chunks = fp::ChunkAssembler(run_id, k, run.info.n_ticks);
      it = pending_.emplace(Key{run_id, k}, std::move(p)).first;
    }
    return it->second;
  }

  void erase_pending(const Key& key) {
    pending_.erase(key);
    waiting_.erase(key);
  }

  void drop_pending(const std::string& run_id) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->first.first == run_id) {
        waiting_.erase(it->first);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void publish_committed(const std::string& run_id, int k, std::size_t samples,
                         std::uint64_t checksum, bool ok, const std::string& message) {
    fjm::LearningCommitted c;
    c.run_id(run_id);
    c.iteration(k);
    c.samples(static_cast<int32_t>(samples));
    c.checksum(checksum);
    c.ok(ok);
    c.message(bounded(message));
    if (!committed_.write(c))
      spdlog::error("could not publish learning_committed of run '{}' iteration {}", run_id, k);
  }

  // A sample that will never let iteration k complete: tell the controller instead of letting
  // it wait for a commit that cannot come.
  void fail_iteration(const std::string& run_id, int k, const std::string& message) {
    spdlog::error("run '{}' iteration {}: {}", run_id, k, message);
    erase_pending(Key{run_id, k});
    publish_committed(run_id, k, 0, 0, false, message);
  }

  // ---- resume request -----------------------------------------------------------------------

  void handle(const fjm::ResumeRequest& req) {
    const auto t0 = Clock::now();
    ++requests_;
    const std::string id = fp::str(req.run_id());
    const std::string hash = req.scenario_hash().to_string();
    spdlog::info("resume request for run '{}' (request {}, scenario {}{})", id, req.request_id(),
                 hash, req.new_run() ? ", new run" : "");

    if (req.request_id() != 0) {
      auto it = answered_.find(id);
      if (it != answered_.end() && it->second.request_id() == req.request_id()) {
        spdlog::info("run '{}': request {} seen before, answering it again", id,
                     req.request_id());
        send_reply(it->second, t0);
        return;
      }
    }

    fjm::ResumeReply reply;
    reply.run_id(id);
    reply.request_id(req.request_id());
    reply.next_iteration(0);
    reply.last_iteration(-1);
    reply.n_ticks(0);
    auto refuse = [&](const std::string& why) {
      spdlog::warn("run '{}' refused: {}", id, why);
      reply.status(fjm::RESUME_REFUSED);
      reply.message(bounded(why));
      remember_and_send(id, reply, t0);
    };
    if (id.empty()) return refuse("empty run id");

    // A (re)started controller: whatever was buffered for this run belongs to a dead one.
    drop_pending(id);
    RunState* run = lookup(id);
    if (run && run->info.archived_from) {
      return refuse("run '" + id + "' is the archived history of '" + *run->info.archived_from +
                    "'; it is not resumed");
    }

    if (!run || req.new_run()) {
      // A new run (or a run started afresh): the scenario text must be valid and match its hash
      // before anything is archived or created.
      fjm::Scenario sc;
      try {
        sc = fjm::parse_scenario(req.scenario_yaml(), "<resume request>");
      } catch (const std::exception& e) {
        return refuse(e.what());
      }
      const std::string text_hash = fjm::scenario_hash_hex(sc);
      if (text_hash != hash) {
        return refuse("scenario text and hash disagree (the text hashes to " + text_hash +
                      ", the request says " + hash + ")");
      }
      std::string archived_note;
      if (run) {
        const auto ta = Clock::now();
        const std::string new_id = store_.archive_run(id);
        runs_.erase(id);
        run = nullptr;
        archived_note = "previous history archived as " + new_id;
        spdlog::info("run '{}': {} ({:.1f} ms)", id, archived_note, ms_since(ta));
      }
      fjm::RunInfo info;
      info.run_id = id;
      info.scenario_name = sc.name;
      info.method = fjm::to_string(sc.controller.method);
      info.scenario_yaml = req.scenario_yaml();
      info.scenario_hash = hash;
      info.n_ticks = sc.timing.ticks();
      info.dt = sc.timing.dt;
      info.iterations_planned = sc.timing.iterations;
      store_.create_run(info);
      unknown_.erase(id);
      runs_[id] = RunState{*store_.find_run(id), -1};
      spdlog::info("run '{}' created: scenario '{}' ({}, {}), n = {}, dt = {}, {} iterations", id,
                   info.scenario_name, info.method, hash, info.n_ticks, info.dt,
                   info.iterations_planned);
      reply.status(fjm::RESUME_NEW_RUN);
      reply.n_ticks(info.n_ticks);
      reply.message(bounded(archived_note.empty() ? "new run" : archived_note));
      return remember_and_send(id, reply, t0);
    }

    if (run->info.scenario_hash != hash) {
      return refuse("run '" + id + "' was stored with scenario " + run->info.scenario_hash +
                    " (" + run->info.scenario_name + "), not " + hash +
                    "; use --new-run or another --run-id");
    }
    run->last = store_.last_committed(id);
    reply.status(fjm::RESUME_RESUME);
    reply.last_iteration(run->last);
    reply.next_iteration(run->last + 1);
    reply.n_ticks(run->info.n_ticks);
    reply.message(bounded(run->last >= 0 ? "resuming after iteration " + std::to_string(run->last)
                                         : "resuming: no iteration committed yet"));
    spdlog::info("run '{}' resumed: last committed iteration {}, next {}", id, run->last,
                 run->last + 1);
    remember_and_send(id, reply, t0);
  }

  void remember_and_send(const std::string& id, const fjm::ResumeReply& reply,
                         Clock::time_point t0) {
    if (reply.request_id() != 0) answered_[id] = reply;
    send_reply(reply, t0);
  }

  // The reply, then (RESUME with a committed iteration) the stored learning trajectory of the
  // last committed iteration on "fjm/learning_restore".
  void send_reply(fjm::ResumeReply reply, Clock::time_point t0) {
    const std::string id = fp::str(reply.run_id());
    // The requester's readers may be discovered a little after its request arrived.
    if (!reply_.wait_for_matched(10s))
      spdlog::warn("run '{}': no reader of {} matched after 10 s; replying anyway", id,
                   fjm::TOPIC_RESUME_REPLY);
    std::vector<fjm::LearningChunk> chunks;
    double load_ms = 0;
    const int last = reply.last_iteration();
    if (reply.status() == fjm::RESUME_RESUME && last >= 0) {
      const auto tl = Clock::now();
      try {
        RunState* run = lookup(id);
        if (!run) throw std::runtime_error("the run is gone");
        chunks = fp::to_chunks(id, store_.load_learning(id, last, run->info.dt));
      } catch (const std::exception& e) {
        // Never answer RESUME without the trajectory that must follow it.
        reply.status(fjm::RESUME_REFUSED);
        reply.message(bounded("cannot restore iteration " + std::to_string(last) + ": " +
                              e.what()));
        spdlog::error("run '{}' refused: {}", id, reply.message().to_string());
        answered_.erase(id);
      }
      load_ms = ms_since(tl);
    }
    if (!reply_.write(reply)) spdlog::error("run '{}': could not publish the resume reply", id);
    if (chunks.empty()) return;
    const auto tp = Clock::now();
    if (!restore_.wait_for_matched(10s))
      spdlog::warn("run '{}': no reader of {} matched after 10 s; publishing anyway", id,
                   fjm::TOPIC_LEARNING_RESTORE);
    for (const auto& c : chunks) {
      if (!restore_.write(c)) {
        spdlog::error("run '{}': could not publish restore chunk at tick {}", id, c.first_tick());
      }
    }
    spdlog::info(
        "run '{}': restored iteration {} ({} samples, {} chunks): db read {:.1f} ms, publish "
        "{:.1f} ms, request to last chunk {:.1f} ms",
        id, last, chunks.front().total_ticks(), chunks.size(), load_ms, ms_since(tp),
        ms_since(t0));
  }

  // ---- iteration data -----------------------------------------------------------------------

  void handle(const fjm::IterationSummary& s) {
    const std::string id = fp::str(s.run_id());
    const int k = s.iteration();
    RunState* run = lookup(id);
    if (!run) return ignore("summary of an unknown run", id, "iteration " + std::to_string(k));
    if (k < 0) return ignore("summary with a negative iteration", id, std::to_string(k));
    if (k <= run->last) {
      // Transient local: a (re)started memory receives the summaries of committed iterations.
      return ignore("summary of a committed iteration", id, "iteration " + std::to_string(k),
                    spdlog::level::debug);
    }
    if (!fp::all_finite(s)) {
      ++ignored_["summary with non-finite numbers (rejected)"];
      return fail_iteration(id, k, "summary of iteration " + std::to_string(k) +
                                       " has non-finite numbers: rejected");
    }
    Pending& p = pending(id, k, *run);
    p.summary = s;
    spdlog::debug("run '{}' iteration {}: summary (J = {})", id, k, s.J());
    try_complete(id, k);
  }

  void handle(const fjm::LearningChunk& c) {
    const std::string id = fp::str(c.run_id());
    const int k = c.iteration();
    RunState* run = lookup(id);
    if (!run)
      return ignore("learning chunk of an unknown run", id, "iteration " + std::to_string(k));
    if (k < 0) return ignore("learning chunk with a negative iteration", id, std::to_string(k));
    Pending& p = pending(id, k, *run);
    std::string why;
    switch (p.chunks.add(c, &why)) {
      case fp::ChunkAssembler::Added::Ok:
        break;
      case fp::ChunkAssembler::Added::Duplicate:
        return ignore("duplicate learning chunk", id,
                      "iteration " + std::to_string(k) + ", tick " + std::to_string(c.first_tick()),
                      spdlog::level::info);
      case fp::ChunkAssembler::Added::Foreign:  // cannot happen: keyed by (run, iteration)
        return ignore("learning chunk of another iteration", id, std::to_string(k));
      case fp::ChunkAssembler::Added::Invalid:
        ++ignored_["invalid learning chunk (rejected)"];
        return fail_iteration(id, k, "learning chunk at tick " + std::to_string(c.first_tick()) +
                                         " rejected: " + why);
    }
    try_complete(id, k);
  }

  void handle(const fjm::TrackingError& e) {
    const std::string id = fp::str(e.run_id());
    const int k = e.iteration();
    RunState* run = lookup(id);
    if (!run) return ignore("tracking error of an unknown run", id, "", spdlog::level::info);
    if (k <= run->last) {
      return ignore("tracking error of a committed iteration", id,
                    "iteration " + std::to_string(k) + ", tick " + std::to_string(e.tick()),
                    spdlog::level::info);
    }
    if (e.tick() < 0 || e.tick() > run->info.n_ticks || !std::isfinite(e.t())) {
      return ignore("tracking error with a tick or time out of range (rejected)", id,
                    "iteration " + std::to_string(k) + ", tick " + std::to_string(e.tick()),
                    spdlog::level::err);
    }
    Pending* p = &pending(id, k, *run);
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
    p->traces.push_back(fjm::protocol::from_tracking_error(e));
    p->last_trace = Clock::now();
    if (p->ready_since) try_complete(id, k);  // waiting for this trace tail
  }

  // Commits (or confirms) iteration k of run `id` once it is complete. force: do not wait for
  // the trace tail any longer (shutdown).
  void try_complete(const std::string& id, int k, bool force = false) {
    RunState* run = lookup(id);
    auto it = pending_.find(Key{id, k});
    if (!run || it == pending_.end()) {
      waiting_.erase(Key{id, k});
      return;
    }
    Pending& p = it->second;
    if (!p.chunks.complete()) return;

    if (k <= run->last) {
      // A resend after a controller restart: confirm against what is stored, never rewrite.
      const auto& lt = p.chunks.trajectory();
      const std::uint64_t sum = fp::checksum(lt);
      const auto stored = store_.stored_checksum(id, k);
      const bool ok = stored && *stored == sum;
      const std::string msg =
          ok ? "iteration " + std::to_string(k) + " was already committed (same checksum)"
             : "iteration " + std::to_string(k) + " was already committed with checksum " +
                   fjm::LearningStore::checksum_hex(stored.value_or(0)) + ", the resend has " +
                   fjm::LearningStore::checksum_hex(sum) + ": kept the stored one";
      spdlog::log(ok ? spdlog::level::info : spdlog::level::err, "run '{}': {}", id, msg);
      ++resends_;
      publish_committed(id, k, lt.samples(), sum, ok, msg);
      erase_pending(Key{id, k});
      return;
    }
    if (!p.summary) return;
    if (k > run->last + 1) {
      fail_iteration(id, k,
                     "iteration " + std::to_string(k) + " arrives before " +
                         std::to_string(k - 1) + " is committed");
      return;
    }

    // The trace is complete with its final tick (n, or the abort tick); samples of one writer
    // arrive in order. Without it, wait a little for a tail still on its way.
    const int final_tick =
        p.summary->abort_tick() >= 0 ? p.summary->abort_tick() : run->info.n_ticks;
    const bool trace_done = !p.traces.empty() && p.traces.back().tick >= final_tick;
    if (!trace_done && !force && trace_grace_.count() > 0) {
      const auto now = Clock::now();
      if (!p.ready_since) {
        p.ready_since = now;
        spdlog::debug("run '{}' iteration {}: complete, waiting up to {} ms for the trace tail "
                      "({} rows, last tick {}, final tick {})",
                      id, k, trace_grace_.count(), p.traces.size(),
                      p.traces.empty() ? -1 : p.traces.back().tick, final_tick);
      }
      if (now < deadline_of(p)) {
        waiting_.insert(Key{id, k});
        return;
      }
    }
    if (!trace_done) {
      spdlog::debug("run '{}' iteration {}: committing with a trace of {} rows (final tick {} "
                    "not received)",
                    id, k, p.traces.size(), final_tick);
    }

    const fjm::IterationSummary summary = *p.summary;
    fjm::LearningTrajectory lt = p.chunks.take();
    std::vector<fjm::TraceRow> traces = std::move(p.traces);
    erase_pending(Key{id, k});
    const std::uint64_t sum = fp::checksum(lt);
    double secs = 0;
    try {
      secs = store_.commit_iteration(id, fp::from_summary(summary), lt, traces,
                                     summary.wall_time_s());
    } catch (const std::exception& e) {
      fail_iteration(id, k, std::string("commit failed: ") + e.what());
      return;
    }
    run->last = k;
    ++commits_;
    publish_committed(id, k, lt.samples(), sum, true, "committed");
    spdlog::info(
        "run '{}' iteration {} committed: {} learning samples, {} trace rows, commit {:.1f} ms "
        "(J = {:.6g}, checksum {})",
        id, k, lt.samples(), traces.size(), secs * 1e3, summary.J(),
        fjm::LearningStore::checksum_hex(sum));
    // The WAL goes back into the file now, after the controller has its confirmation.
    spdlog::debug("checkpoint {:.1f} ms", store_.checkpoint() * 1e3);
  }

  fjm::LearningStore& store_;
  const std::chrono::milliseconds trace_grace_;
  ft::Participant& participant_;
  ft::Writer<fjm::ResumeReply, fjm::ResumeReplyPubSubType> reply_;
  ft::Writer<fjm::LearningChunk, fjm::LearningChunkPubSubType> restore_;
  ft::Writer<fjm::LearningCommitted, fjm::LearningCommittedPubSubType> committed_;
  std::unique_ptr<ft::Reader<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>> request_reader_;
  std::unique_ptr<ft::Reader<fjm::IterationSummary, fjm::IterationSummaryPubSubType>>
      summary_reader_;
  std::unique_ptr<ft::Reader<fjm::LearningChunk, fjm::LearningChunkPubSubType>> chunk_reader_;
  std::unique_ptr<ft::Reader<fjm::TrackingError, fjm::TrackingErrorPubSubType>> tracking_reader_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> queue_;
  bool stopping_ = false;
  std::thread worker_;

  // Worker-thread state.
  std::map<std::string, RunState> runs_;
  std::set<std::string> unknown_;
  std::map<Key, Pending> pending_;
  std::set<Key> waiting_;  // complete iterations waiting for their trace tail
  std::map<std::string, fjm::ResumeReply> answered_;
  std::map<std::string, long> ignored_;
  std::set<std::string> warned_;
  long commits_ = 0, resends_ = 0, requests_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fjm-memory: the learning memory of fjm-ailc. Stores every committed iteration of every run\n"
      "(figures, learning trajectories, tracking traces) in one SQLite file and hands the last\n"
      "committed learning trajectory back to a resuming controller."};
  std::string db_path = "fjm-memory.db";
  int trace_grace_ms = 200;
  fjm::app::CommonOptions common;
  app.add_option("--db", db_path, "SQLite file (created if missing; default fjm-memory.db)");
  app.add_option("--trace-grace-ms", trace_grace_ms,
                 "How long a complete iteration waits for the rest of its tracking-error trace "
                 "when the trace's final tick has not arrived (default 200; 0: never waits)")
      ->check(CLI::Range(0, 60000));
  fjm::app::add_common_options(app, common);
  app.remove_option(app.get_option("--run-id"));  // the memory serves every run
  CLI11_PARSE(app, argc, argv);

  fjm::app::setup_logging("fjm-memory", common.log_level);
  fjm::app::install_signal_handlers();
  try {
    fjm::LearningStore store(db_path);
    store.set_auto_checkpoint(false);  // checkpoint() after each confirmed commit instead
    spdlog::info("learning memory {} ({} runs stored)", store.path(), store.runs().size());
    ft::Participant participant = fjm::app::make_participant(common, "fjm-memory");
    MemoryService service(store, participant, std::chrono::milliseconds(trace_grace_ms));
    service.start();
    spdlog::info("ready");
    while (!fjm::app::stop_requested()) std::this_thread::sleep_for(50ms);
    spdlog::info("stopping: finishing queued work");
    service.stop();
    service.log_totals();
    spdlog::info("closed {}", store.path());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
