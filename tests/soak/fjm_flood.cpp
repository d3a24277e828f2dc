// fjm-flood: writes junk samples to the topics one service reads, as a hostile or broken
// participant would (tests/soak/flood_rss.sh). Every sample is junk the service must ignore
// (counted by its filter) without keeping it: other run ids, stale attempts, iterations out of
// range, non-finite numbers, learning chunks of the largest bounded size. Nothing it writes
// can change a correct run's result: no START or commit of the run under test.
//
//   fjm-flood --domain D --target plant|controller|memory --run-id ID [--count N] [--seed S]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/writer.hpp"

namespace ft = fjm::transport;
using namespace std::chrono_literals;

namespace {

template <class T, class P>
struct Out {
  ft::Writer<T, P> w;
  // The topic's QoS (control_command with the liveliness the plant's reader requests); at the
  // end every sample is delivered before the process exits.
  Out(ft::Participant& p, const std::string& topic)
      : w(p, topic,
          topic == fjm::TOPIC_CONTROL_COMMAND
              ? ft::qos_for_topic(topic).with_liveliness(std::chrono::milliseconds(1000))
              : ft::qos_for_topic(topic)) {}
  ~Out() { w.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)); }
};

std::string junk_run(std::mt19937_64& rng) { return "junk-" + std::to_string(rng() % 5000); }

double junk_number(std::mt19937_64& rng) {
  switch (rng() % 4) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return 1e308;
    default: return std::uniform_real_distribution<double>(-10, 10)(rng);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  long count = 10000;
  unsigned long long seed = 1;
  std::string target, run_id, profile;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--domain") domain = std::atoi(v.c_str());
    else if (a == "--target") target = v;
    else if (a == "--run-id") run_id = v;
    else if (a == "--count") count = std::atol(v.c_str());
    else if (a == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (a == "--profile") profile = v;
    else {
      std::fprintf(stderr, "fjm-flood: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (target != "plant" && target != "controller" && target != "memory") {
    std::fprintf(stderr, "usage: fjm-flood --domain D --target plant|controller|memory --run-id ID "
                         "[--count N] [--seed S] [--profile FILE]\n");
    return 2;
  }
  std::mt19937_64 rng(seed);
  ft::Participant part(domain, profile);
  long written = 0, refused = 0;
  auto put = [&](auto& out, const auto& s) { (out.w.write(s) ? written : refused)++; };

  if (target == "plant") {
    Out<fjm::TrialCommand, fjm::TrialCommandPubSubType> trial(part, fjm::TOPIC_TRIAL_COMMAND);
    Out<fjm::ControlCommand, fjm::ControlCommandPubSubType> cmd(part, fjm::TOPIC_CONTROL_COMMAND);
    trial.w.wait_for_matched(5s);
    cmd.w.wait_for_matched(5s);
    for (long i = 0; i < count; ++i) {
      if (i % 10 == 0) {  // starts, aborts and stops of other runs only
        fjm::TrialCommand t;
        t.run_id(junk_run(rng));
        t.iteration(int(rng() % 100000));
        t.attempt(uint32_t(rng()));
        t.command(int(rng() % 4));
        t.n_ticks(int(rng() % 10000000));
        t.dt(junk_number(rng));
        put(trial, t);
      }
      fjm::ControlCommand c;  // this run's id, attempts that never were
      c.run_id(rng() % 2 ? run_id : junk_run(rng));
      c.iteration(int(rng() % 100000) - 10);
      c.attempt(uint32_t(rng()) | 0x80000000u);
      c.tick(int(rng() % 100000000) - 10);
      c.u(junk_number(rng));
      put(cmd, c);
    }
  } else if (target == "controller") {
    Out<fjm::PlantState, fjm::PlantStatePubSubType> state(part, fjm::TOPIC_PLANT_STATE);
    Out<fjm::LearningCommitted, fjm::LearningCommittedPubSubType> committed(
        part, fjm::TOPIC_LEARNING_COMMITTED);
    Out<fjm::ResumeReply, fjm::ResumeReplyPubSubType> reply(part, fjm::TOPIC_RESUME_REPLY);
    Out<fjm::LearningChunk, fjm::LearningChunkPubSubType> restore(part, fjm::TOPIC_LEARNING_RESTORE);
    state.w.wait_for_matched(5s);
    for (long i = 0; i < count; ++i) {
      fjm::PlantState s;
      s.run_id(rng() % 2 ? run_id : junk_run(rng));
      s.iteration(int(rng() % 100000) - 10);
      s.attempt(uint32_t(rng()) | 0x80000000u);
      s.tick(int(rng() % 100000000) - 10);
      s.t(junk_number(rng));
      for (auto& x : s.x()) x = junk_number(rng);
      put(state, s);
      if (i % 10 == 0) {
        fjm::LearningCommitted c;  // other runs, or iterations this run never reaches
        const bool own = rng() % 2;
        c.run_id(own ? run_id : junk_run(rng));
        c.iteration(own ? 1000000 + int(rng() % 1000) : int(rng() % 100));
        c.checksum(rng());
        c.ok(rng() % 2);
        c.message(std::string(200, 'j'));
        put(committed, c);
        fjm::ResumeReply r;  // request ids nobody asked
        r.run_id(own ? run_id : junk_run(rng));
        r.request_id(rng() | 1);
        r.status(int(rng() % 3));
        put(reply, r);
      }
      if (i % 50 == 0) {  // the largest bounded restore chunks, of runs nobody resumes
        fjm::LearningChunk ch;
        ch.run_id(junk_run(rng));
        ch.iteration(int(rng() % 1000));
        ch.first_tick(0);
        ch.count(fjm::CHUNK_TICKS);
        ch.total_ticks(fjm::CHUNK_TICKS);
        ch.theta().assign(size_t(fjm::CHUNK_TICKS) * fjm::THETA_DIM, 1.0);
        ch.delta().assign(fjm::CHUNK_TICKS, 1.0);
        put(restore, ch);
      }
    }
  } else {
    Out<fjm::LearningChunk, fjm::LearningChunkPubSubType> chunk(part, fjm::TOPIC_LEARNING_CHUNK);
    Out<fjm::TrackingError, fjm::TrackingErrorPubSubType> tracking(part, fjm::TOPIC_TRACKING_ERROR);
    Out<fjm::IterationSummary, fjm::IterationSummaryPubSubType> summary(
        part, fjm::TOPIC_ITERATION_SUMMARY);
    chunk.w.wait_for_matched(5s);
    for (long i = 0; i < count; ++i) {
      fjm::TrackingError e;  // this run, iterations far ahead; other runs
      const bool own = rng() % 2;
      e.run_id(own ? run_id : junk_run(rng));
      e.iteration(own ? 1000 + int(rng() % 100000) : int(rng() % 100));
      e.tick(int(rng() % 1000000));
      e.t(junk_number(rng));
      e.e1(junk_number(rng));
      put(tracking, e);
      if (i % 10 == 0) {
        fjm::IterationSummary s;
        s.run_id(own ? run_id : junk_run(rng));
        s.iteration(own ? 1000 + int(rng() % 100000) : int(rng() % 100));
        s.J(junk_number(rng));
        s.ticks(int(rng() % 10000000));
        put(summary, s);
      }
      if (i % 20 == 0) {  // the largest bounded chunks, of iterations that never complete
        fjm::LearningChunk ch;
        ch.run_id(own ? run_id : junk_run(rng));
        ch.iteration(own ? 1000 + int(rng() % 100000) : int(rng() % 100));
        ch.first_tick(int(rng() % 1000) * fjm::CHUNK_TICKS);
        ch.count(fjm::CHUNK_TICKS);
        ch.total_ticks(1000 * fjm::CHUNK_TICKS);
        ch.theta().assign(size_t(fjm::CHUNK_TICKS) * fjm::THETA_DIM, 1.0);
        ch.delta().assign(fjm::CHUNK_TICKS, 1.0);
        put(chunk, ch);
      }
    }
  }
  std::printf("fjm-flood: %s: %ld junk samples written, %ld refused by the writer\n", target.c_str(),
              written, refused);
  return 0;
}
