// fjm_transport: every topic type round-trips field by field; the XML profiles load and apply;
// a missing or broken profile file gives a clear error.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <cstdio>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"

namespace ft = fjm::transport;
using namespace std::chrono_literals;

namespace {

int test_domain() { return 100 + static_cast<int>(getpid() % 100); }

// Collects the samples a Reader's callback hands over.
template <class T>
struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<T> samples;

  void push(const T& s) {
    std::lock_guard<std::mutex> lock(mutex);
    samples.push_back(s);
    cv.notify_all();
  }
  bool wait_for(size_t count, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, timeout, [&] { return samples.size() >= count; });
  }
};

// One writer on `a`, one reader on `b`: write `sent`, return what arrives within 5 s.
template <class T, class PST>
std::optional<T> round_trip(ft::Participant& a, ft::Participant& b, const std::string& topic,
                            const T& sent) {
  const ft::Qos qos = ft::qos_for_topic(topic);
  Inbox<T> inbox;
  ft::Reader<T, PST> reader(b, topic, qos, [&](const T& s) { inbox.push(s); });
  ft::Writer<T, PST> writer(a, topic, qos);
  EXPECT_TRUE(writer.wait_for_matched(5s)) << topic;
  EXPECT_TRUE(reader.wait_for_matched(5s)) << topic;
  EXPECT_TRUE(writer.write(sent)) << topic;
  if (!inbox.wait_for(1, 5s)) return std::nullopt;
  std::lock_guard<std::mutex> lock(inbox.mutex);
  EXPECT_EQ(inbox.samples.size(), 1u) << topic;
  return inbox.samples.front();
}

class TransportTest : public ::testing::Test {
 protected:
  ft::Participant a{test_domain()};
  ft::Participant b{test_domain()};
};

fjm::PlantState make_state() {
  fjm::PlantState s;
  s.run_id("run-7f3a");
  s.iteration(3);
  s.tick(1234);
  s.t(1.234);
  s.x({0.1, -0.2, 0.30000000000000004, -4e-300});
  s.applied_torque(-2.5);
  s.x_true({0.1000001, -0.2, 0.3, 5e-310});  // the simulated plant's true state
  return s;
}

fjm::LearningChunk make_chunk(int32_t count) {
  fjm::LearningChunk c;
  c.run_id("run-7f3a");
  c.iteration(5);
  c.first_tick(1000);
  c.count(count);
  c.total_ticks(10001);
  for (int32_t i = 0; i < count * 11; ++i) c.theta().push_back(0.5 * i - 1e-9);
  for (int32_t i = 0; i < count; ++i) c.delta().push_back(-1.0 / (i + 1));
  return c;
}

}  // namespace

TEST_F(TransportTest, TrialCommand) {
  fjm::TrialCommand c;
  c.run_id("run-7f3a");
  c.iteration(4);
  c.command(fjm::TRIAL_START);
  c.initial_state({0.1, 0.2, 0.3, 0.4});
  c.n_ticks(10000);
  c.dt(1e-3);
  auto got = round_trip<fjm::TrialCommand, fjm::TrialCommandPubSubType>(
      a, b, fjm::TOPIC_TRIAL_COMMAND, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
  EXPECT_EQ(got->run_id().to_string(), "run-7f3a");
  EXPECT_EQ(got->initial_state()[3], 0.4);
}

TEST_F(TransportTest, PlantState) {
  const fjm::PlantState s = make_state();
  auto got = round_trip<fjm::PlantState, fjm::PlantStatePubSubType>(
      a, b, fjm::TOPIC_PLANT_STATE, s);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == s);
  EXPECT_EQ(got->x()[2], 0.30000000000000004);  // bit-exact doubles
  EXPECT_EQ(got->x()[3], -4e-300);
  EXPECT_EQ(got->x_true()[0], 0.1000001);
  EXPECT_EQ(got->x_true()[3], 5e-310);
}

TEST_F(TransportTest, ControlCommand) {
  fjm::ControlCommand c;
  c.run_id("run-7f3a");
  c.iteration(2);
  c.tick(99);
  c.u(-17.25);
  auto got = round_trip<fjm::ControlCommand, fjm::ControlCommandPubSubType>(
      a, b, fjm::TOPIC_CONTROL_COMMAND, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
}

TEST_F(TransportTest, TrackingError) {
  fjm::TrackingError e;
  e.run_id("run-7f3a");
  e.iteration(1);
  e.tick(7);
  e.t(0.007);
  e.y_d(1.0);
  e.x1(0.9);
  e.e1(-0.1);
  e.e_r(-0.05);
  e.eps1(-0.05);
  e.s(0.3);
  e.lower(-0.2);
  e.upper(0.2);
  e.u(11.0);
  e.u_sat(10.0);
  auto got = round_trip<fjm::TrackingError, fjm::TrackingErrorPubSubType>(
      a, b, fjm::TOPIC_TRACKING_ERROR, e);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == e);
}

TEST_F(TransportTest, IterationSummary) {
  fjm::IterationSummary s;
  s.run_id("run-7f3a");
  s.iteration(9);
  s.J(0.125);
  s.max_abs_e1_after_Ts(1e-3);
  s.violated(true);
  s.abort_tick(-1);
  s.delta_T(0.5);
  for (int i = 0; i < 11; ++i) s.theta_T()[i] = i * 0.1;
  s.wall_time_s(2.5);
  s.ticks(10001);
  auto got = round_trip<fjm::IterationSummary, fjm::IterationSummaryPubSubType>(
      a, b, fjm::TOPIC_ITERATION_SUMMARY, s);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == s);
  EXPECT_TRUE(got->violated());
}

TEST_F(TransportTest, LearningChunkSmallAndLarge) {
  for (const char* topic : {fjm::TOPIC_LEARNING_CHUNK.c_str(), fjm::TOPIC_LEARNING_RESTORE.c_str()}) {
    const fjm::LearningChunk c = make_chunk(3);
    auto got = round_trip<fjm::LearningChunk, fjm::LearningChunkPubSubType>(a, b, topic, c);
    ASSERT_TRUE(got) << topic;
    EXPECT_TRUE(*got == c) << topic;
  }
  // The bound of the IDL (CHUNK_TICKS = 500): 500 ticks * 12 doubles = 48 kB, fragmented on the
  // wire; one tick more is refused by the writer (the type is bounded).
  const fjm::LearningChunk big = make_chunk(500);
  ft::Participant c{test_domain()};
  ft::Participant d{test_domain()};
  auto got = round_trip<fjm::LearningChunk, fjm::LearningChunkPubSubType>(
      c, d, fjm::TOPIC_LEARNING_CHUNK, big);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->theta().size(), 5500u);
  EXPECT_TRUE(*got == big);
  ft::Writer<fjm::LearningChunk, fjm::LearningChunkPubSubType> w(
      c, fjm::TOPIC_LEARNING_CHUNK, ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK));
  EXPECT_FALSE(w.write(make_chunk(501)));
}

TEST_F(TransportTest, LearningCommitted) {
  fjm::LearningCommitted c;
  c.run_id("run-7f3a");
  c.iteration(5);
  c.samples(10001);
  c.checksum(0xfedcba9876543210ULL);
  c.ok(true);
  c.message("committed in 3 ms");
  auto got = round_trip<fjm::LearningCommitted, fjm::LearningCommittedPubSubType>(
      a, b, fjm::TOPIC_LEARNING_COMMITTED, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
  EXPECT_EQ(got->checksum(), 0xfedcba9876543210ULL);
}

TEST_F(TransportTest, ResumeRequestAndReply) {
  fjm::ResumeRequest q;
  q.run_id("run-7f3a");
  q.scenario_hash("0123456789abcdef0123456789abcdef");  // 32 characters: the bound
  q.new_run(false);
  q.request_id(0x1122334455667788ULL);
  auto got_q = round_trip<fjm::ResumeRequest, fjm::ResumeRequestPubSubType>(
      a, b, fjm::TOPIC_RESUME_REQUEST, q);
  ASSERT_TRUE(got_q);
  EXPECT_TRUE(*got_q == q);

  fjm::ResumeReply r;
  r.run_id("run-7f3a");
  r.request_id(0x1122334455667788ULL);
  r.status(fjm::RESUME_REFUSED);
  r.next_iteration(6);
  r.last_iteration(5);
  r.message(std::string(256, 'm'));
  r.n_ticks(10001);
  auto got_r = round_trip<fjm::ResumeReply, fjm::ResumeReplyPubSubType>(
      b, a, fjm::TOPIC_RESUME_REPLY, r);
  ASSERT_TRUE(got_r);
  EXPECT_TRUE(*got_r == r);
}

// Intra-process delivery off: the samples go through the transports (shared memory, then UDP).
TEST(TransportWire, PlantStateThroughShmAndUdp) {
  eprosima::fastrtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
  for (bool udp_only : {false, true}) {
    ft::ParticipantOptions o;
    o.domain_id = test_domain();
    o.udp_only = udp_only;
    ft::Participant a(o);
    ft::Participant b(o);
    const fjm::PlantState s = make_state();
    auto got = round_trip<fjm::PlantState, fjm::PlantStatePubSubType>(
        a, b, fjm::TOPIC_PLANT_STATE, s);
    ASSERT_TRUE(got) << "udp_only=" << udp_only;
    EXPECT_TRUE(*got == s);
  }
}

TEST_F(TransportTest, TransientLocalSummaryReachesLateReader) {
  const ft::Qos qos = ft::qos_for_topic(fjm::TOPIC_ITERATION_SUMMARY);
  ft::Writer<fjm::IterationSummary, fjm::IterationSummaryPubSubType> writer(
      a, fjm::TOPIC_ITERATION_SUMMARY, qos);
  for (int k = 0; k < 3; ++k) {
    fjm::IterationSummary s;
    s.run_id("late");
    s.iteration(k);
    ASSERT_TRUE(writer.write(s));
  }
  Inbox<fjm::IterationSummary> inbox;
  ft::Reader<fjm::IterationSummary, fjm::IterationSummaryPubSubType> reader(
      b, fjm::TOPIC_ITERATION_SUMMARY, qos, [&](const auto& s) { inbox.push(s); });
  ASSERT_TRUE(inbox.wait_for(3, 5s));
  std::lock_guard<std::mutex> lock(inbox.mutex);
  EXPECT_EQ(inbox.samples[0].iteration(), 0);
  EXPECT_EQ(inbox.samples[2].iteration(), 2);
}

TEST_F(TransportTest, PollingReaderAndLivelinessEvents) {
  const auto lease = 300ms;
  ft::Qos qos = ft::qos_keep_all_reliable().with_liveliness(lease);
  std::mutex mutex;
  int alive = -1;
  ft::ReaderEvents events;
  events.on_liveliness_changed = [&](const auto& st) {
    std::lock_guard<std::mutex> lock(mutex);
    alive = st.alive_count;
  };
  ft::Reader<fjm::ControlCommand, fjm::ControlCommandPubSubType> reader(
      b, fjm::TOPIC_CONTROL_COMMAND, qos, {}, events);
  ft::Writer<fjm::ControlCommand, fjm::ControlCommandPubSubType> writer(
      a, fjm::TOPIC_CONTROL_COMMAND, qos);
  ASSERT_TRUE(writer.wait_for_matched(5s));
  EXPECT_EQ(writer.matched_count(), 1);
  fjm::ControlCommand c;
  c.tick(42);
  ASSERT_TRUE(writer.write(c));
  fjm::ControlCommand got;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  bool taken = false;
  while (!(taken = reader.take(got)) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(taken);
  EXPECT_EQ(got.tick(), 42);
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(alive, 1);
}

TEST(TransportQos, TopicTable) {
  EXPECT_TRUE(ft::qos_for_topic("fjm/plant_state").keep_all);
  EXPECT_FALSE(ft::qos_for_topic("fjm/trial_command").keep_all);
  EXPECT_EQ(ft::qos_for_topic("fjm/trial_command").depth, 1);
  EXPECT_TRUE(ft::qos_for_topic("fjm/iteration_summary").transient_local);
  EXPECT_THROW(ft::qos_for_topic("fjm/nope"), ft::TransportError);
  EXPECT_THROW(ft::qos_keep_last_reliable(0), ft::TransportError);
  // A depth above Fast DDS's default max_samples_per_instance (400) must still be consistent.
  ft::Participant p(test_domain());
  ft::Writer<fjm::TrackingError, fjm::TrackingErrorPubSubType> w(
      p, fjm::TOPIC_TRACKING_ERROR, ft::qos_keep_last_reliable(5000));
  EXPECT_EQ(w.raw()->get_qos().history().depth, 5000);
}

TEST(TransportProfile, DefaultProfileLoadsAndApplies) {
  ft::Participant before(test_domain());  // a participant before the file: it must still apply
  ft::Participant p(test_domain(), FJM_PROFILE_FILE);
  EXPECT_EQ(p.name(), "fjm_default");
  // Loopback only: UDPv4 restricted to 127.0.0.1, no builtin transports (no shared memory).
  const auto& t = p.raw()->get_qos().transport();
  EXPECT_FALSE(t.use_builtin_transports);
  EXPECT_EQ(t.user_transports.size(), 1u);
  EXPECT_EQ(p.raw()->get_qos().wire_protocol().builtin.discovery_config.leaseDuration.seconds, 10);
  // The default data_writer / data_reader profiles reach the publisher / subscriber defaults.
  const auto wq = p.publisher()->get_default_datawriter_qos();
  EXPECT_EQ(wq.reliable_writer_qos().times.heartbeatPeriod.seconds, 0);
  EXPECT_EQ(wq.reliable_writer_qos().times.heartbeatPeriod.nanosec, 100000000u);
  const auto rq = p.subscriber()->get_default_datareader_qos();
  EXPECT_EQ(rq.reliable_reader_qos().times.heartbeatResponseDelay.nanosec, 0u);
}

TEST(TransportProfile, UdpOnlyProfile) {
  ft::Participant p(test_domain(), FJM_PROFILE_FILE, "udp_only");
  EXPECT_EQ(p.name(), "fjm_udp_only");
  const auto& t = p.raw()->get_qos().transport();
  EXPECT_FALSE(t.use_builtin_transports);
  ASSERT_EQ(t.user_transports.size(), 1u);
  // No shared-memory transport: data-sharing (which bypasses the transports) is off too.
  EXPECT_FALSE(p.data_sharing());
  ft::Writer<fjm::PlantState, fjm::PlantStatePubSubType> w(p, fjm::TOPIC_PLANT_STATE,
                                                          ft::qos_keep_all_reliable());
  EXPECT_EQ(w.raw()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
}

TEST(TransportProfile, UdpOnlyOptionTurnsDataSharingOff) {
  ft::ParticipantOptions o;
  o.domain_id = test_domain();
  EXPECT_FALSE(ft::Participant(o).data_sharing());  // off by default
  o.data_sharing = true;
  EXPECT_TRUE(ft::Participant(o).data_sharing());
  o.udp_only = true;
  ft::Participant p(o);
  EXPECT_FALSE(p.data_sharing());
  EXPECT_FALSE(p.raw()->get_qos().transport().use_builtin_transports);
  ft::Reader<fjm::PlantState, fjm::PlantStatePubSubType> r(p, fjm::TOPIC_PLANT_STATE,
                                                          ft::qos_keep_all_reliable());
  EXPECT_EQ(r.raw()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
}

TEST(TransportProfile, MissingFileGivesClearError) {
  try {
    ft::Participant p(test_domain(), "/nonexistent/fjm_profiles.xml");
    FAIL() << "no error for a missing profile file";
  } catch (const ft::TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/fjm_profiles.xml"), std::string::npos);
  }
}

TEST(TransportProfile, InvalidFileGivesClearError) {
  const std::string path =
      ::testing::TempDir() + "fjm_bad_profile_" + std::to_string(getpid()) + ".xml";
  const char* documents[] = {
      // truncated
      "<dds><profiles><participant profile_name=\"x\"><rtps>",
      // well formed, but not Fast DDS's schema
      "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
      "<profiles><participant profile_name=\"x\"><rtps><nonsense>1</nonsense></rtps>"
      "</participant></profiles></dds>"};
  for (const char* document : documents) {
    std::ofstream(path) << document;
    try {
      ft::Participant p(test_domain(), path);
      ADD_FAILURE() << "no error for an invalid profile file: " << document;
    } catch (const ft::TransportError& e) {
      EXPECT_NE(std::string(e.what()).find("could not load"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  std::remove(path.c_str());
}

TEST(TransportProfile, UnknownProfileNameGivesClearError) {
  try {
    ft::Participant p(test_domain(), FJM_PROFILE_FILE, "no_such_profile");
    FAIL() << "no error for an unknown profile name";
  } catch (const ft::TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

TEST(TransportEnv, DomainFromEnv) {
  unsetenv("FJM_DOMAIN");
  EXPECT_EQ(ft::domain_from_env_or(17), 17);
  setenv("FJM_DOMAIN", "42", 1);
  EXPECT_EQ(ft::domain_from_env_or(17), 42);
  setenv("FJM_DOMAIN", "4x", 1);
  EXPECT_THROW(ft::domain_from_env_or(17), ft::TransportError);
  setenv("FJM_DOMAIN", "233", 1);
  EXPECT_THROW(ft::domain_from_env_or(17), ft::TransportError);
  unsetenv("FJM_DOMAIN");
}
