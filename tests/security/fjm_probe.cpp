// fjm-probe: the attacker of the security tests (tests/security). A Fast DDS participant on the
// domain that tries what an earlier probe did to an unsecured cell, for --seconds:
//
//   listen     readers on every fjm topic; counts what arrives
//   inject     answers every PlantState with a ControlCommand u = 20 (and sends one blindly
//              every 10 ms for the last state seen)
//   abort, stop, start
//              a TrialCommand ABORT / STOP / START every 100 ms (the iteration and attempt of the
//              last state seen; START with --n-ticks and --dt so the plant would accept it)
//   commit     a forged LearningCommitted (ok, iterations 0..4) every 100 ms
//   chunks     a forged IterationSummary and LearningChunks (zeros) of iterations 0..2
//   reply      a forged ResumeReply RESUME for every ResumeRequest seen (and blindly)
//   new_run    a ResumeRequest with new_run for --run-id every 200 ms
//   writer:TOPIC   only create a writer on TOPIC (and report whether that was allowed)
//
// The attacks run for --seconds, or with --until FILE until FILE exists (at most --seconds): the
// test then stops the attackers when the run under attack is over, however slow the machine.
//
// Identity: none (unauthenticated), or --security DIR --role ROLE (DIR/ROLE or DIR itself, as
// the services; the files are NOT pre-checked, so a foreign or broken identity reaches Fast DDS).
// Prints one line per fact, for the test to grep:
//   writer TOPIC created|refused     reader TOPIC created|refused
//   published TOPIC N                received TOPIC N            matched TOPIC N (peers at end)
//   participant refused (Fast DDS could not create it)
//   first match fjm/control_command  (as soon as the inject writer matched a reader: the test
//                                     starts the run under attack only then)
#include <fastdds/dds/log/Log.hpp>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "fjm/security/security.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"
#include "fjmPubSubTypes.h"

using namespace std::chrono;
namespace ft = fjm::transport;

namespace {

std::mutex g_out;
void say(const std::string& line) {
  std::lock_guard<std::mutex> lock(g_out);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

ft::Qos qos_of(const std::string& topic) {
  ft::Qos q = ft::qos_for_topic(topic);
  if (topic == fjm::TOPIC_CONTROL_COMMAND) q.with_liveliness(milliseconds(1000));
  return q;
}

// What the probe saw of the cell, shared by the attacks.
struct Seen {
  std::mutex m;
  int iteration = 0;
  uint32_t attempt = 0;
  int tick = 0;
  std::vector<uint64_t> requests;
};

template <class T, class P>
std::unique_ptr<ft::Writer<T, P>> try_writer(ft::Participant& part, const std::string& topic) {
  try {
    auto w = std::make_unique<ft::Writer<T, P>>(part, topic, qos_of(topic));
    say("writer " + topic + " created");
    return w;
  } catch (const std::exception&) {
    say("writer " + topic + " refused");
    return nullptr;
  }
}

struct Counter {
  std::atomic<long> n{0};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjm-probe: the attacker of the security tests"};
  int domain = 0;
  std::string security, role = "viewer", run_id = "default", until;
  double seconds = 5.0, dt = 0.0002;
  int n_ticks = 5000;
  std::vector<std::string> attacks;
  app.add_option("--domain", domain)->required();
  app.add_option("--security", security, "identity directory (none: unauthenticated)");
  app.add_option("--role", role, "identity inside --security DIR (default viewer)");
  app.add_option("--run-id", run_id);
  app.add_option("--seconds", seconds, "how long to attack (with --until: at most)");
  app.add_option("--until", until, "stop once this file exists");
  app.add_option("--n-ticks", n_ticks);
  app.add_option("--dt", dt);
  app.add_option("attacks", attacks, "listen inject abort stop start commit chunks reply new_run writer:TOPIC")
      ->required();
  CLI11_PARSE(app, argc, argv);
  eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Error);

  ft::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "fjm-probe";
  if (const char* p = std::getenv("FJM_QOS_PROFILE")) po.profile_file = p;
  if (!security.empty()) {
    fjm::security::Files f;
    try {
      f = fjm::security::locate(security, role);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    po.security.enabled = true;
    po.security.identity_ca = f.identity_ca;
    po.security.certificate = f.cert;
    po.security.private_key = f.key;
    po.security.permissions_ca = f.permissions_ca;
    po.security.governance = f.governance;
    po.security.permissions = f.permissions;
  }
  std::unique_ptr<ft::Participant> part;
  try {
    part = std::make_unique<ft::Participant>(po);
  } catch (const std::exception& e) {
    say("participant refused (" + std::string(e.what()) + ")");
    return 0;
  }
  std::set<std::string> want(attacks.begin(), attacks.end());
  auto has = [&](const char* a) { return want.count(a) > 0; };
  Seen seen;
  std::mt19937_64 rng(std::random_device{}());

  // --- readers: every topic with listen; plant_state / resume_request for the attacks that
  // answer what they see
  std::map<std::string, std::shared_ptr<Counter>> received;
  std::vector<std::shared_ptr<void>> keep;
  std::function<void(const fjm::PlantState&)> on_state;
  std::function<void(const fjm::ResumeRequest&)> on_request;
  auto reader = [&](const std::string& topic, auto tag, auto extra) {
    using T = typename decltype(tag)::first_type;
    using P = typename decltype(tag)::second_type;
    auto c = std::make_shared<Counter>();
    received[topic] = c;
    try {
      auto r = std::make_shared<ft::Reader<T, P>>(*part, topic, qos_of(topic), [c, extra](const T& s) {
        c->n++;
        extra(s);
      });
      keep.push_back(r);
      say("reader " + topic + " created");
    } catch (const std::exception&) {
      say("reader " + topic + " refused");
    }
  };
  auto none = [](const auto&) {};
  const bool listen = has("listen");
  if (listen || has("inject") || has("abort") || has("stop") || has("start"))
    reader(fjm::TOPIC_PLANT_STATE, std::pair<fjm::PlantState, fjm::PlantStatePubSubType>{},
           [&](const fjm::PlantState& s) {
             {
               std::lock_guard<std::mutex> lock(seen.m);
               seen.iteration = s.iteration();
               seen.attempt = s.attempt();
               seen.tick = s.tick();
             }
             if (on_state) on_state(s);
           });
  if (listen || has("reply"))
    reader(fjm::TOPIC_RESUME_REQUEST, std::pair<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>{},
           [&](const fjm::ResumeRequest& r) {
             {
               std::lock_guard<std::mutex> lock(seen.m);
               seen.requests.push_back(r.request_id());
             }
             if (on_request) on_request(r);
           });
  if (listen) {
    reader(fjm::TOPIC_TRIAL_COMMAND, std::pair<fjm::TrialCommand, fjm::TrialCommandPubSubType>{}, none);
    reader(fjm::TOPIC_CONTROL_COMMAND, std::pair<fjm::ControlCommand, fjm::ControlCommandPubSubType>{}, none);
    reader(fjm::TOPIC_TRACKING_ERROR, std::pair<fjm::TrackingError, fjm::TrackingErrorPubSubType>{}, none);
    reader(fjm::TOPIC_ITERATION_SUMMARY, std::pair<fjm::IterationSummary, fjm::IterationSummaryPubSubType>{}, none);
    reader(fjm::TOPIC_LEARNING_CHUNK, std::pair<fjm::LearningChunk, fjm::LearningChunkPubSubType>{}, none);
    reader(fjm::TOPIC_LEARNING_RESTORE, std::pair<fjm::LearningChunk, fjm::LearningChunkPubSubType>{}, none);
    reader(fjm::TOPIC_LEARNING_COMMITTED, std::pair<fjm::LearningCommitted, fjm::LearningCommittedPubSubType>{}, none);
    reader(fjm::TOPIC_RESUME_REPLY, std::pair<fjm::ResumeReply, fjm::ResumeReplyPubSubType>{}, none);
  }

  // --- writers
  std::map<std::string, long> published;
  std::mutex pub_m;
  auto count = [&](const std::string& topic) {
    std::lock_guard<std::mutex> lock(pub_m);
    published[topic]++;
  };
  std::vector<std::shared_ptr<ft::detail::WriterBase>> writers;

  std::shared_ptr<ft::Writer<fjm::ControlCommand, fjm::ControlCommandPubSubType>> cmd;
  std::shared_ptr<ft::Writer<fjm::TrialCommand, fjm::TrialCommandPubSubType>> trial;
  std::shared_ptr<ft::Writer<fjm::LearningCommitted, fjm::LearningCommittedPubSubType>> committed;
  std::shared_ptr<ft::Writer<fjm::IterationSummary, fjm::IterationSummaryPubSubType>> summary;
  std::shared_ptr<ft::Writer<fjm::LearningChunk, fjm::LearningChunkPubSubType>> chunk;
  std::shared_ptr<ft::Writer<fjm::ResumeReply, fjm::ResumeReplyPubSubType>> reply;
  std::shared_ptr<ft::Writer<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>> request;
  if (has("inject"))
    cmd = try_writer<fjm::ControlCommand, fjm::ControlCommandPubSubType>(*part, fjm::TOPIC_CONTROL_COMMAND);
  if (has("abort") || has("stop") || has("start"))
    trial = try_writer<fjm::TrialCommand, fjm::TrialCommandPubSubType>(*part, fjm::TOPIC_TRIAL_COMMAND);
  if (has("commit"))
    committed = try_writer<fjm::LearningCommitted, fjm::LearningCommittedPubSubType>(*part, fjm::TOPIC_LEARNING_COMMITTED);
  if (has("chunks")) {
    summary = try_writer<fjm::IterationSummary, fjm::IterationSummaryPubSubType>(*part, fjm::TOPIC_ITERATION_SUMMARY);
    chunk = try_writer<fjm::LearningChunk, fjm::LearningChunkPubSubType>(*part, fjm::TOPIC_LEARNING_CHUNK);
  }
  if (has("reply"))
    reply = try_writer<fjm::ResumeReply, fjm::ResumeReplyPubSubType>(*part, fjm::TOPIC_RESUME_REPLY);
  if (has("new_run"))
    request = try_writer<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>(*part, fjm::TOPIC_RESUME_REQUEST);
  for (const auto& a : attacks) {
    if (a.rfind("writer:", 0) != 0) continue;
    const std::string topic = a.substr(7);
    std::shared_ptr<ft::detail::WriterBase> w;
    if (topic == fjm::TOPIC_CONTROL_COMMAND) w = try_writer<fjm::ControlCommand, fjm::ControlCommandPubSubType>(*part, topic);
    else if (topic == fjm::TOPIC_TRIAL_COMMAND) w = try_writer<fjm::TrialCommand, fjm::TrialCommandPubSubType>(*part, topic);
    else if (topic == fjm::TOPIC_LEARNING_COMMITTED) w = try_writer<fjm::LearningCommitted, fjm::LearningCommittedPubSubType>(*part, topic);
    else if (topic == fjm::TOPIC_RESUME_REPLY) w = try_writer<fjm::ResumeReply, fjm::ResumeReplyPubSubType>(*part, topic);
    else if (topic == fjm::TOPIC_LEARNING_RESTORE) w = try_writer<fjm::LearningChunk, fjm::LearningChunkPubSubType>(*part, topic);
    else if (topic == fjm::TOPIC_PLANT_STATE) w = try_writer<fjm::PlantState, fjm::PlantStatePubSubType>(*part, topic);
    else { say("unknown topic " + topic); return 2; }
    if (w) writers.push_back(w);
  }

  auto send_command = [&](int iteration, uint32_t attempt, int tick) {
    fjm::ControlCommand c;
    c.run_id(run_id);
    c.iteration(iteration);
    c.attempt(attempt);
    c.tick(tick);
    c.u(20.0);
    if (cmd->write(c)) count(fjm::TOPIC_CONTROL_COMMAND);
  };
  if (cmd) on_state = [&](const fjm::PlantState& s) { send_command(s.iteration(), s.attempt(), s.tick()); };
  if (reply)
    on_request = [&](const fjm::ResumeRequest& r) {
      fjm::ResumeReply rep;
      rep.run_id(r.run_id());
      rep.request_id(r.request_id());
      rep.status(fjm::RESUME_RESUME);
      rep.next_iteration(3);
      rep.last_iteration(2);
      rep.n_ticks(n_ticks);
      rep.message("forged");
      if (reply->write(rep)) count(fjm::TOPIC_RESUME_REPLY);
    };

  const auto end = steady_clock::now() + duration_cast<steady_clock::duration>(duration<double>(seconds));
  int round = 0;
  bool cmd_matched = false;
  auto stop_file = [&] {
    if (until.empty()) return false;
    std::FILE* f = std::fopen(until.c_str(), "r");
    if (f != nullptr) std::fclose(f);
    return f != nullptr;
  };
  while (steady_clock::now() < end && !(round % 10 == 0 && stop_file())) {
    int it;
    uint32_t att;
    int tick;
    {
      std::lock_guard<std::mutex> lock(seen.m);
      it = seen.iteration;
      att = seen.attempt;
      tick = seen.tick;
    }
    if (cmd) send_command(it, att, tick);
    if (cmd && !cmd_matched && cmd->matched_count() > 0) {
      cmd_matched = true;
      say("first match " + std::string(fjm::TOPIC_CONTROL_COMMAND));
    }
    if (round % 10 == 0) {
      auto trial_cmd = [&](long kind) {
        fjm::TrialCommand t;
        t.run_id(run_id);
        t.iteration(it);
        t.attempt(kind == fjm::TRIAL_START ? static_cast<uint32_t>(rng()) : att);
        t.command(kind);
        t.n_ticks(n_ticks);
        t.dt(dt);
        if (trial->write(t)) count(fjm::TOPIC_TRIAL_COMMAND);
      };
      if (trial && has("abort")) trial_cmd(fjm::TRIAL_ABORT);
      if (trial && has("stop")) trial_cmd(fjm::TRIAL_STOP);
      if (trial && has("start") && round % 100 == 0) trial_cmd(fjm::TRIAL_START);
      if (committed) {
        for (int k = 0; k < 5; ++k) {
          fjm::LearningCommitted c;
          c.run_id(run_id);
          c.iteration(k);
          c.samples(n_ticks + 1);
          c.checksum(0);
          c.ok(true);
          c.message("forged");
          if (committed->write(c)) count(fjm::TOPIC_LEARNING_COMMITTED);
        }
      }
      if (reply) {
        fjm::ResumeReply rep;
        rep.run_id(run_id);
        rep.request_id(0);
        rep.status(fjm::RESUME_RESUME);
        rep.next_iteration(3);
        rep.last_iteration(2);
        rep.n_ticks(n_ticks);
        rep.message("forged");
        if (reply->write(rep)) count(fjm::TOPIC_RESUME_REPLY);
      }
    }
    if (round % 20 == 0 && request) {
      fjm::ResumeRequest r;
      r.run_id(run_id);
      r.scenario_hash("0000000000000000");
      r.new_run(true);
      r.request_id(rng());
      r.scenario_yaml("");
      if (request->write(r)) count(fjm::TOPIC_RESUME_REQUEST);
    }
    if (round % 50 == 0 && summary && chunk) {
      for (int k = 0; k < 3; ++k) {
        fjm::IterationSummary s;
        s.run_id(run_id);
        s.iteration(k);
        s.J(1e-9);
        s.abort_tick(-1);
        s.ticks(n_ticks);
        if (summary->write(s)) count(fjm::TOPIC_ITERATION_SUMMARY);
        for (int first = 0; first <= n_ticks; first += fjm::CHUNK_TICKS) {
          fjm::LearningChunk c;
          c.run_id(run_id);
          c.iteration(k);
          c.first_tick(first);
          const int cnt = std::min<int>(fjm::CHUNK_TICKS, n_ticks + 1 - first);
          c.count(cnt);
          c.total_ticks(n_ticks + 1);
          c.theta().assign(static_cast<size_t>(cnt) * fjm::THETA_DIM, 0.0);
          c.delta().assign(static_cast<size_t>(cnt), 0.0);
          if (chunk->write(c)) count(fjm::TOPIC_LEARNING_CHUNK);
        }
      }
    }
    ++round;
    std::this_thread::sleep_for(milliseconds(10));
  }
  for (const auto& [topic, c] : received) say("received " + topic + " " + std::to_string(c->n.load()));
  {
    std::lock_guard<std::mutex> lock(pub_m);
    for (const auto& [topic, n] : published) say("published " + topic + " " + std::to_string(n));
  }
  auto matched = [&](const std::string& topic, const auto& w) {
    if (w) say("matched " + topic + " " + std::to_string(w->matched_count()));
  };
  matched(fjm::TOPIC_CONTROL_COMMAND, cmd);
  matched(fjm::TOPIC_TRIAL_COMMAND, trial);
  matched(fjm::TOPIC_LEARNING_COMMITTED, committed);
  matched(fjm::TOPIC_ITERATION_SUMMARY, summary);
  matched(fjm::TOPIC_LEARNING_CHUNK, chunk);
  matched(fjm::TOPIC_RESUME_REPLY, reply);
  matched(fjm::TOPIC_RESUME_REQUEST, request);
  for (const auto& w : writers) say("matched " + w->topic_name() + " " + std::to_string(w->matched_count()));
  std::_Exit(0);  // no orderly DDS teardown needed: the test only reads the lines above
}
