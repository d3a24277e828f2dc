// fjm-memory: the learning memory service. The logic is fjm::nodes::MemoryNode (common/nodes);
// this is its DDS wiring (either vendor, fjm/app/backend.hpp): the listeners only queue the samples,
// one worker thread feeds them to the node in arrival order (so a listener never waits, not even
// for a commit) and calls its timer at its deadlines and when a reply/restore reader matches.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "fjm.h"
#include "fjm/app/app.hpp"
#include "fjm/app/serial_worker.hpp"
#include "fjm/app/backend.hpp"
#include "fjm/cli/cli.hpp"
#include "fjm/nodes/memory_node.hpp"
#include "fjm/store/store.hpp"

namespace {

namespace ft = fjm::transport;
using Event =
    std::variant<fjm::ResumeRequest, fjm::IterationSummary, fjm::LearningChunk, fjm::TrackingError>;
using Worker = fjm::app::SerialWorker<Event>;

template <class T>
std::unique_ptr<fjm::app::Inbox<T>> queue_reader(fjm::app::Backend& p, const std::string& topic,
                                                 Worker& worker) {
  return std::make_unique<fjm::app::Inbox<T>>(p, topic, [&worker](const T& s) { worker.push(s); });
}

// The store's open failures with the table's exit codes (a newer schema 8; damaged, not an
// fjm-ailc database, cannot be opened or upgraded 7): refused before anything is written.
fjm::LearningStore open_store(const std::string& path) {
  try {
    return fjm::LearningStore(path);
  } catch (const fjm::StoreOpenError& e) {
    throw fjm::ExitError(e.kind() == fjm::StoreOpenError::NewerSchema ? fjm::kExitNewerSchema
                                                                     : fjm::kExitNotDatabase,
                         e.what());
  }
}

// The heap an event holds while it is queued (the samples' sequences and strings).
std::size_t event_bytes(const Event& ev) {
  std::size_t heap = 0;
  if (const auto* c = std::get_if<fjm::LearningChunk>(&ev))
    heap = (c->theta().size() + c->delta().size()) * sizeof(double);
  else if (const auto* r = std::get_if<fjm::ResumeRequest>(&ev))
    heap = r->scenario_yaml().size();
  return sizeof(Event) + heap;
}

int run(const std::string& db_path, int trace_grace_ms, const fjm::app::CommonOptions& common) {
  fjm::LearningStore store = open_store(db_path);
  store.set_auto_checkpoint(false);  // the node checkpoints after each confirmed commit instead
  if (const auto from = store.upgraded_from())
    spdlog::info("{}: upgraded from schema version {} to {}", store.path(), *from, store.schema_version());
  spdlog::info("learning memory {} ({} runs stored)", store.path(), store.runs().size());
  fjm::app::Backend participant = fjm::app::make_backend(common, "fjm-memory");

  // The worker first: a reply/restore reader matching wakes the node's timer (held replies).
  std::optional<fjm::nodes::MemoryNode> node;
  // Bounded queue (SerialWorker::Limits: 100 000 events, 64 MiB): a flood that outruns the worker
  // is dropped and counted, never buffered without end.
  Worker worker({[&](Event& ev, auto now) { std::visit([&](auto& s) { node->handle(s, now); }, ev); },
                 [&](auto now) { node->on_timer(now); }, [&] { return node->next_deadline(); },
                 [&](auto now) { node->finish(now); }, &event_bytes});
  fjm::app::OutboxEvents on_match{[&worker](const auto&) { worker.wake(); }};
  using fjm::app::Outbox;
  auto qos = [](const std::string& topic) { return ft::qos_for_topic(topic); };
  Outbox<fjm::ResumeReply> reply(
      participant, fjm::TOPIC_RESUME_REPLY, qos(fjm::TOPIC_RESUME_REPLY), on_match);
  Outbox<fjm::LearningChunk> restore(
      participant, fjm::TOPIC_LEARNING_RESTORE, qos(fjm::TOPIC_LEARNING_RESTORE), on_match);
  Outbox<fjm::LearningCommitted> committed(
      participant, fjm::TOPIC_LEARNING_COMMITTED);
  fjm::nodes::MemoryNode::Options options;
  options.trace_grace = std::chrono::milliseconds(trace_grace_ms);
  node.emplace(store, reply, restore, committed, options);
  worker.start();
  {
    auto requests = queue_reader<fjm::ResumeRequest>(
        participant, fjm::TOPIC_RESUME_REQUEST, worker);
    auto summaries = queue_reader<fjm::IterationSummary>(
        participant, fjm::TOPIC_ITERATION_SUMMARY, worker);
    auto chunks = queue_reader<fjm::LearningChunk>(
        participant, fjm::TOPIC_LEARNING_CHUNK, worker);
    auto traces = queue_reader<fjm::TrackingError>(
        participant, fjm::TOPIC_TRACKING_ERROR, worker);
    spdlog::info("ready");
    while (!fjm::app::stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    spdlog::info("stopping: finishing queued work");
  }  // no new samples; the worker finishes what is queued (an in-flight commit included)
  worker.stop();
  for (const auto& line : node->totals_lines()) spdlog::info("{}", line);
  if (const auto dropped = worker.dropped())
    spdlog::warn("totals: {} samples dropped because the worker's queue was full", dropped);
  spdlog::info("closed {}", store.path());
  return fjm::app::exit_code(fjm::kExitOk);  // 12 when its identity expired while running
}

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
  fjm::add_exit_code_footer(app);
  if (const int rc = fjm::parse_command_line(app, argc, argv); rc >= 0) return rc;

  fjm::app::setup_logging("fjm-memory", common.log_level);
  fjm::app::install_signal_handlers();
  return fjm::guarded_main(
      "fjm-memory", [&] { return run(db_path, trace_grace_ms, common); },
      [](const std::string& m) { spdlog::error("{}", m); });
}
