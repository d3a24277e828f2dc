// fjm_transport and fjm_transport_cyclone: every topic type round-trips field by field on both
// DDS vendors (typed tests: the backend is the type parameter, FastDds and CycloneDds run the
// same tests); the converters fastddsgen C++ <-> idlc C round-trip every field; the QoS each
// vendor applied (read back from the entities) is the one table's; the Fast DDS XML profiles load
// and apply; a missing or broken profile file gives a clear error.
#include <dirent.h>
#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <cstdio>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include "test_domain.hpp"

#include "fjm.h"
#include "fjmPubSubTypes.h"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/pubsub_of.hpp"
#include "fjm/transport/qos.hpp"
#include "fjm/transport/reader.hpp"
#include "fjm/transport/writer.hpp"
#ifdef FJM_HAVE_CYCLONEDDS
#include "fjm/cyclone/convert.hpp"
#include "fjm/cyclone/endpoints.hpp"
#include "fjm/cyclone/participant.hpp"
#include "fjm/cyclone/qos.hpp"
#endif

namespace ft = fjm::transport;
using namespace std::chrono_literals;

namespace {

// 100..189, one per running test process (tests/common/test_domain.hpp).
int test_domain() { return fjm::testing::claim_test_domain(100, 90); }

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

using ft::PubSubOf;

// The backends of the typed tests: a participant on the test domain, its Writer<T> / Reader<T>.
struct FastDds {
  using Participant = ft::Participant;
  template <class T> using Writer = ft::Writer<T, typename PubSubOf<T>::type>;
  template <class T> using Reader = ft::Reader<T, typename PubSubOf<T>::type>;
  using ReaderEvents = ft::ReaderEvents;
  static Participant make() { return Participant(test_domain()); }
};
#ifdef FJM_HAVE_CYCLONEDDS
namespace fc = fjm::cyclone;
struct CycloneDds {
  using Participant = fc::Participant;
  template <class T> using Writer = fc::Writer<T>;
  template <class T> using Reader = fc::Reader<T>;
  using ReaderEvents = fc::ReaderEvents;
  static Participant make() { return Participant(test_domain(), "file://" FJM_CYCLONE_CONFIG); }
};
using Backends = ::testing::Types<FastDds, CycloneDds>;
#else
using Backends = ::testing::Types<FastDds>;
#endif
struct BackendName {
  template <class B>
  static std::string GetName(int) {
    return std::is_same_v<B, FastDds> ? "FastDds" : "CycloneDds";
  }
};

// One writer on `a`, one reader on `b`: write `sent`, return what arrives within 5 s.
template <class B, class T>
std::optional<T> round_trip(typename B::Participant& a, typename B::Participant& b,
                            const std::string& topic, const T& sent) {
  const ft::Qos qos = ft::qos_for_topic(topic);
  Inbox<T> inbox;
  typename B::template Reader<T> reader(b, topic, qos, [&](const T& s) { inbox.push(s); });
  typename B::template Writer<T> writer(a, topic, qos);
  EXPECT_TRUE(writer.wait_for_matched(5s)) << topic;
  EXPECT_TRUE(reader.wait_for_matched(5s)) << topic;
  EXPECT_TRUE(writer.write(sent)) << topic;
  if (!inbox.wait_for(1, 5s)) return std::nullopt;
  std::lock_guard<std::mutex> lock(inbox.mutex);
  EXPECT_EQ(inbox.samples.size(), 1u) << topic;
  return inbox.samples.front();
}

template <class B>
class TransportTest : public ::testing::Test {
 protected:
  typename B::Participant a = B::make();
  typename B::Participant b = B::make();
};
TYPED_TEST_SUITE(TransportTest, Backends, BackendName);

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

TYPED_TEST(TransportTest, TrialCommand) {
  fjm::TrialCommand c;
  c.run_id("run-7f3a");
  c.iteration(4);
  c.command(fjm::TRIAL_START);
  c.initial_state({0.1, 0.2, 0.3, 0.4});
  c.n_ticks(10000);
  c.dt(1e-3);
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_TRIAL_COMMAND, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
  EXPECT_EQ(got->run_id().to_string(), "run-7f3a");
  EXPECT_EQ(got->initial_state()[3], 0.4);
}

TYPED_TEST(TransportTest, PlantState) {
  const fjm::PlantState s = make_state();
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_PLANT_STATE, s);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == s);
  EXPECT_EQ(got->x()[2], 0.30000000000000004);  // bit-exact doubles
  EXPECT_EQ(got->x()[3], -4e-300);
  EXPECT_EQ(got->x_true()[0], 0.1000001);
  EXPECT_EQ(got->x_true()[3], 5e-310);
}

TYPED_TEST(TransportTest, ControlCommand) {
  fjm::ControlCommand c;
  c.run_id("run-7f3a");
  c.iteration(2);
  c.tick(99);
  c.u(-17.25);
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_CONTROL_COMMAND, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
}

TYPED_TEST(TransportTest, TrackingError) {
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
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_TRACKING_ERROR, e);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == e);
}

TYPED_TEST(TransportTest, IterationSummary) {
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
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_ITERATION_SUMMARY, s);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == s);
  EXPECT_TRUE(got->violated());
}

TYPED_TEST(TransportTest, LearningChunkSmallAndLarge) {
  for (const char* topic : {fjm::TOPIC_LEARNING_CHUNK.c_str(), fjm::TOPIC_LEARNING_RESTORE.c_str()}) {
    const fjm::LearningChunk c = make_chunk(3);
    auto got = round_trip<TypeParam>(this->a, this->b, topic, c);
    ASSERT_TRUE(got) << topic;
    EXPECT_TRUE(*got == c) << topic;
  }
  // The bound of the IDL (CHUNK_TICKS = 500): 500 ticks * 12 doubles = 48 kB, fragmented on the
  // wire; one tick more is refused by the writer (the type is bounded). Both with the model
  // state at its bound (MODEL_DIM = 8 doubles): without it a 501-tick chunk fits in the
  // slack the model sequence adds to the type's maximal size.
  auto with_model = [](fjm::LearningChunk c) {
    c.model(std::vector<double>(std::size_t(fjm::MODEL_DIM), 0.25));
    return c;
  };
  const fjm::LearningChunk big = with_model(make_chunk(500));
  auto c = TypeParam::make();
  auto d = TypeParam::make();
  auto got = round_trip<TypeParam>(c, d, fjm::TOPIC_LEARNING_CHUNK, big);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->theta().size(), 5500u);
  EXPECT_TRUE(*got == big);
  typename TypeParam::template Writer<fjm::LearningChunk> w(
      c, fjm::TOPIC_LEARNING_CHUNK, ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK));
  EXPECT_FALSE(w.write(with_model(make_chunk(501))));
}

TYPED_TEST(TransportTest, LearningCommitted) {
  fjm::LearningCommitted c;
  c.run_id("run-7f3a");
  c.iteration(5);
  c.samples(10001);
  c.checksum(0xfedcba9876543210ULL);
  c.ok(true);
  c.message("committed in 3 ms");
  auto got = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_LEARNING_COMMITTED, c);
  ASSERT_TRUE(got);
  EXPECT_TRUE(*got == c);
  EXPECT_EQ(got->checksum(), 0xfedcba9876543210ULL);
}

TYPED_TEST(TransportTest, ResumeRequestAndReply) {
  fjm::ResumeRequest q;
  q.run_id("run-7f3a");
  q.scenario_hash("0123456789abcdef0123456789abcdef");  // 32 characters: the bound
  q.new_run(false);
  q.request_id(0x1122334455667788ULL);
  auto got_q = round_trip<TypeParam>(this->a, this->b, fjm::TOPIC_RESUME_REQUEST, q);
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
  auto got_r = round_trip<TypeParam>(this->b, this->a, fjm::TOPIC_RESUME_REPLY, r);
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
    auto got = round_trip<FastDds>(a, b, fjm::TOPIC_PLANT_STATE, s);
    ASSERT_TRUE(got) << "udp_only=" << udp_only;
    EXPECT_TRUE(*got == s);
  }
}

TYPED_TEST(TransportTest, TransientLocalSummaryReachesLateReader) {
  const ft::Qos qos = ft::qos_for_topic(fjm::TOPIC_ITERATION_SUMMARY);
  typename TypeParam::template Writer<fjm::IterationSummary> writer(
      this->a, fjm::TOPIC_ITERATION_SUMMARY, qos);
  for (int k = 0; k < 3; ++k) {
    fjm::IterationSummary s;
    s.run_id("late");
    s.iteration(k);
    ASSERT_TRUE(writer.write(s));
  }
  Inbox<fjm::IterationSummary> inbox;
  typename TypeParam::template Reader<fjm::IterationSummary> reader(
      this->b, fjm::TOPIC_ITERATION_SUMMARY, qos, [&](const auto& s) { inbox.push(s); });
  ASSERT_TRUE(inbox.wait_for(3, 5s));
  std::lock_guard<std::mutex> lock(inbox.mutex);
  EXPECT_EQ(inbox.samples[0].iteration(), 0);
  EXPECT_EQ(inbox.samples[2].iteration(), 2);
}

TYPED_TEST(TransportTest, PollingReaderAndLivelinessEvents) {
  const auto lease = 300ms;
  ft::Qos qos = ft::qos_keep_all_reliable().with_liveliness(lease);
  std::mutex mutex;
  int alive = -1;
  typename TypeParam::ReaderEvents events;
  events.on_liveliness_changed = [&](const auto& st) {
    std::lock_guard<std::mutex> lock(mutex);
    alive = st.alive_count;
  };
  typename TypeParam::template Reader<fjm::ControlCommand> reader(
      this->b, fjm::TOPIC_CONTROL_COMMAND, qos, {}, events);
  typename TypeParam::template Writer<fjm::ControlCommand> writer(
      this->a, fjm::TOPIC_CONTROL_COMMAND, qos);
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
  // The per-tick pair keeps the last kLockstepDepth (a dead reader must not grow the writer).
  for (const char* t : {"fjm/plant_state", "fjm/control_command"}) {
    EXPECT_FALSE(ft::qos_for_topic(t).keep_all) << t;
    EXPECT_EQ(ft::qos_for_topic(t).depth, ft::kLockstepDepth) << t;
  }
  EXPECT_TRUE(ft::qos_for_topic("fjm/learning_chunk").keep_all);
  // Keep all is bounded: 200 000 samples a writer (outlasts a dead reader's lease), 5000 a reader
  // (drained by its listener; a full reliable reader refuses and the writer repeats).
  const auto chunk = ft::qos_for_topic("fjm/learning_chunk");
  EXPECT_EQ(ft::to_writer_qos(chunk, eprosima::fastdds::dds::DataWriterQos()).resource_limits().max_samples, 200000);
  EXPECT_EQ(ft::to_reader_qos(chunk, eprosima::fastdds::dds::DataReaderQos()).resource_limits().max_samples, 5000);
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
  // A dead process is dropped after 3 s; announcements every 0.5 s (a restart is found at once).
  const auto& disc = p.raw()->get_qos().wire_protocol().builtin.discovery_config;
  EXPECT_EQ(disc.leaseDuration.seconds, 3);
  EXPECT_EQ(disc.leaseDuration_announcementperiod.seconds, 0);
  EXPECT_EQ(disc.leaseDuration_announcementperiod.nanosec, 500000000u);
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

// ---- the QoS each vendor applied, read back from the entities, for every topic ----

namespace {

// What a writer or reader of a topic reports about its QoS, vendor-neutral.
struct Applied {
  bool reliable = false;
  bool keep_all = false;
  int depth = 0;
  bool transient_local = false;
  bool automatic_liveliness = false;
  long long lease_ms = -1;  // -1: infinite
  int max_samples = 0;      // resource limit; -1: unlimited
  bool deadline_infinite = false;  // no topic of the table has a deadline
  bool operator==(const Applied& o) const {
    return reliable == o.reliable && keep_all == o.keep_all && depth == o.depth &&
           deadline_infinite == o.deadline_infinite &&
           transient_local == o.transient_local &&
           automatic_liveliness == o.automatic_liveliness && lease_ms == o.lease_ms;
  }
};
std::ostream& operator<<(std::ostream& os, const Applied& a) {
  return os << "{reliable " << a.reliable << ", keep_all " << a.keep_all << ", depth " << a.depth
            << ", transient_local " << a.transient_local << ", automatic " << a.automatic_liveliness
            << ", lease_ms " << a.lease_ms << ", max_samples " << a.max_samples
            << ", deadline_infinite " << a.deadline_infinite << "}";
}

// What the table asks for (keep all has no depth to compare).
Applied expected(const ft::Qos& q) {
  Applied a;
  a.reliable = q.reliable;
  a.keep_all = q.keep_all;
  a.depth = q.keep_all ? 0 : q.depth;
  a.transient_local = q.transient_local;
  a.automatic_liveliness = true;  // both vendors' default, and what a lease asks for
  a.lease_ms = q.liveliness_lease ? q.liveliness_lease->count() : -1;
  a.deadline_infinite = true;
  return a;
}

template <class EndpointQos>
Applied from_fastdds(const EndpointQos& q) {
  namespace fd = eprosima::fastdds::dds;
  Applied a;
  a.reliable = q.reliability().kind == fd::RELIABLE_RELIABILITY_QOS;
  a.keep_all = q.history().kind == fd::KEEP_ALL_HISTORY_QOS;
  a.depth = a.keep_all ? 0 : q.history().depth;
  a.transient_local = q.durability().kind == fd::TRANSIENT_LOCAL_DURABILITY_QOS;
  a.automatic_liveliness = q.liveliness().kind == fd::AUTOMATIC_LIVELINESS_QOS;
  const auto& d = q.liveliness().lease_duration;
  a.lease_ms = d == eprosima::fastrtps::c_TimeInfinite
                   ? -1
                   : static_cast<long long>(d.seconds) * 1000 + d.nanosec / 1000000;
  a.max_samples = q.resource_limits().max_samples;
  a.deadline_infinite = q.deadline().period == eprosima::fastrtps::c_TimeInfinite;
  return a;
}

#ifdef FJM_HAVE_CYCLONEDDS
Applied from_cyclone(dds_entity_t e) {
  dds_qos_t* q = dds_create_qos();
  EXPECT_EQ(dds_get_qos(e, q), DDS_RETCODE_OK);
  Applied a;
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  EXPECT_TRUE(dds_qget_reliability(q, &rel, &blocking));
  a.reliable = rel == DDS_RELIABILITY_RELIABLE;
  dds_history_kind_t hist;
  int32_t depth;
  EXPECT_TRUE(dds_qget_history(q, &hist, &depth));
  a.keep_all = hist == DDS_HISTORY_KEEP_ALL;
  a.depth = a.keep_all ? 0 : depth;
  dds_durability_kind_t dur;
  EXPECT_TRUE(dds_qget_durability(q, &dur));
  a.transient_local = dur == DDS_DURABILITY_TRANSIENT_LOCAL;
  dds_liveliness_kind_t live;
  dds_duration_t lease;
  EXPECT_TRUE(dds_qget_liveliness(q, &live, &lease));
  a.automatic_liveliness = live == DDS_LIVELINESS_AUTOMATIC;
  a.lease_ms = lease == DDS_INFINITY ? -1 : lease / DDS_NSECS_IN_MSEC;
  int32_t max_samples, max_instances, max_per_instance;
  EXPECT_TRUE(dds_qget_resource_limits(q, &max_samples, &max_instances, &max_per_instance));
  a.max_samples = max_samples;
  dds_duration_t deadline;
  EXPECT_TRUE(dds_qget_deadline(q, &deadline));
  a.deadline_infinite = deadline == DDS_INFINITY;
  if (a.transient_local) {  // what a late reader gets: the table's depth (writer side)
    dds_duration_t cleanup;
    dds_history_kind_t k;
    int32_t d, s1, s2, s3;
    if (dds_qget_durability_service(q, &cleanup, &k, &d, &s1, &s2, &s3) && k == DDS_HISTORY_KEEP_LAST) {
      EXPECT_EQ(d, a.depth) << "durability service depth";
    }
  }
  dds_delete_qos(q);
  return a;
}
#endif

// The QoS of every topic as the services use it (control_command with the plant's liveliness).
ft::Qos service_qos(const std::string& topic) {
  ft::Qos q = ft::qos_for_topic(topic);
  if (topic == "fjm/control_command") q.with_liveliness(1000ms);
  return q;
}

template <class T>
void check_applied(const std::string& topic) {
  SCOPED_TRACE(topic);
  const ft::Qos q = service_qos(topic);
  const Applied want = expected(q);
  ft::Participant fp(test_domain());
  FastDds::Writer<T> fw(fp, topic, q);
  FastDds::Reader<T> fr(fp, topic, q);
  const Applied fw_got = from_fastdds(fw.raw()->get_qos());
  const Applied fr_got = from_fastdds(fr.raw()->get_qos());
  EXPECT_EQ(fw_got, want) << "Fast DDS writer";
  EXPECT_EQ(fr_got, want) << "Fast DDS reader";
  if (q.keep_all) {
    EXPECT_EQ(fw_got.max_samples, ft::kKeepAllMaxSamples);
    EXPECT_EQ(fr_got.max_samples, ft::kKeepAllReaderMaxSamples);
  }
#ifdef FJM_HAVE_CYCLONEDDS
  CycloneDds::Participant cp = CycloneDds::make();
  CycloneDds::Writer<T> cw(cp, topic, q);
  CycloneDds::Reader<T> cr(cp, topic, q);
  const Applied cw_got = from_cyclone(cw.raw());
  const Applied cr_got = from_cyclone(cr.raw());
  EXPECT_EQ(cw_got, want) << "Cyclone DDS writer";
  EXPECT_EQ(cr_got, want) << "Cyclone DDS reader";
  EXPECT_EQ(cw_got, fw_got) << "the vendors' writers differ";
  EXPECT_EQ(cr_got, fr_got) << "the vendors' readers differ";
  if (q.keep_all) {
    EXPECT_EQ(cw_got.max_samples, ft::kKeepAllMaxSamples);
    EXPECT_EQ(cr_got.max_samples, ft::kKeepAllReaderMaxSamples);
  }
#endif
}

}  // namespace

TEST(TransportQos, EveryTopicAppliedAlikeByBothVendors) {
  int checked = 0;
  for (const char* topic : ft::kTopicNames) {
    const std::string t = topic;
    if (t == "fjm/trial_command") check_applied<fjm::TrialCommand>(t);
    else if (t == "fjm/plant_state") check_applied<fjm::PlantState>(t);
    else if (t == "fjm/control_command") check_applied<fjm::ControlCommand>(t);
    else if (t == "fjm/tracking_error") check_applied<fjm::TrackingError>(t);
    else if (t == "fjm/iteration_summary") check_applied<fjm::IterationSummary>(t);
    else if (t == "fjm/learning_chunk" || t == "fjm/learning_restore") check_applied<fjm::LearningChunk>(t);
    else if (t == "fjm/learning_committed") check_applied<fjm::LearningCommitted>(t);
    else if (t == "fjm/resume_request") check_applied<fjm::ResumeRequest>(t);
    else if (t == "fjm/resume_reply") check_applied<fjm::ResumeReply>(t);
    else ADD_FAILURE() << "no type for topic " << t;
    ++checked;
  }
  EXPECT_EQ(checked, 10);
}

#ifdef FJM_HAVE_CYCLONEDDS
// ---- shared memory: which configurations enable it (fjm::cyclone::shared_memory_enabled) ----

TEST(CycloneSharedMemory, EnabledOnlyByAConfigurationThatSetsItTrueLast) {
  const std::string on = "<CycloneDDS><Domain><SharedMemory><Enable>true</Enable></SharedMemory></Domain></CycloneDDS>";
  const std::string off = "<CycloneDDS><Domain><SharedMemory><Enable>false</Enable></SharedMemory></Domain></CycloneDDS>";
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled(""));
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled(fjm::cyclone::kFixedConfig));
  EXPECT_TRUE(fjm::cyclone::shared_memory_enabled(on));
  EXPECT_TRUE(fjm::cyclone::shared_memory_enabled(std::string(fjm::cyclone::kFixedConfig) + "," + on));
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled(on + "," + off));  // the later fragment wins
  EXPECT_TRUE(fjm::cyclone::shared_memory_enabled(off + "," + on));
  EXPECT_TRUE(fjm::cyclone::shared_memory_enabled(
      "<CycloneDDS><Domain><SharedMemory>\n  <Enable> TRUE </Enable>\n</SharedMemory></Domain></CycloneDDS>"));
  // An Enable elsewhere (not under SharedMemory) does not count.
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled("<CycloneDDS><Domain><Security><Enable>true</Enable></Security></Domain></CycloneDDS>"));
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled(
      "<CycloneDDS><Domain><SharedMemory><LogLevel>info</LogLevel></SharedMemory><Security><Enable>true</Enable></Security></Domain></CycloneDDS>"));
  // The shipped files: loopback (default) off, shm on; a file that cannot be read counts as off.
  const std::string dir = std::string(FJM_CYCLONE_CONFIG).substr(0, std::string(FJM_CYCLONE_CONFIG).rfind('/'));
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled("file://" FJM_CYCLONE_CONFIG));
  EXPECT_TRUE(fjm::cyclone::shared_memory_enabled("file://" + dir + "/cyclonedds_shm.xml"));
  EXPECT_FALSE(fjm::cyclone::shared_memory_enabled("file:///nonexistent/fjm.xml"));
}

// ---- the real-time mode: Cyclone's housekeeping threads below the tick path ----

TEST(CycloneRealtime, HousekeepingFragmentOnlyUnderARealtimePolicy) {
  namespace fcy = fjm::cyclone;
  EXPECT_EQ(fcy::realtime_threads_config(SCHED_OTHER, 0), "");
  EXPECT_EQ(fcy::realtime_threads_config(SCHED_BATCH, 0), "");
  EXPECT_EQ(fcy::realtime_threads_config(SCHED_IDLE, 0), "");
  const std::string f50 = fcy::realtime_threads_config(SCHED_FIFO, 50);
  for (const char* name : {"tev", "gc", "dq.builtins"})
    EXPECT_NE(f50.find(std::string("<Thread Name=\"") + name +
                       "\"><Scheduling><Class>realtime</Class><Priority>48</Priority>"),
              std::string::npos)
        << name << " in " << f50;
  // The receive threads and the user data's delivery queue keep the inherited priority.
  for (const char* name : {"recv", "recvUC", "recvMC", "dq.user"})
    EXPECT_EQ(f50.find(std::string("\"") + name + "\""), std::string::npos) << name;
  EXPECT_NE(fcy::realtime_threads_config(SCHED_RR, 10).find("<Priority>8</Priority>"), std::string::npos);
  EXPECT_NE(fcy::realtime_threads_config(SCHED_FIFO, 3).find("<Priority>1</Priority>"), std::string::npos);
  for (int p : {1, 2}) {  // no room below the period thread (p - 1): normal scheduling
    const std::string f = fcy::realtime_threads_config(SCHED_FIFO, p);
    EXPECT_NE(f.find("<Class>timeshare</Class>"), std::string::npos) << p;
    EXPECT_EQ(f.find("<Class>realtime</Class>"), std::string::npos) << p;
  }
  EXPECT_FALSE(fcy::shared_memory_enabled(f50));
  // Under normal scheduling the configuration is what it was: the fixed part, then the user's.
  if (sched_getscheduler(0) == SCHED_OTHER) {
    EXPECT_EQ(fcy::effective_config("file:///x.xml"), std::string(fcy::kFixedConfig) + ",file:///x.xml");
  }
}

namespace {
// The policy and priority of every thread of this process with the name `comm`.
std::vector<std::pair<int, int>> threads_named(const std::string& comm) {
  std::vector<std::pair<int, int>> out;
  std::unique_ptr<DIR, int (*)(DIR*)> dir(opendir("/proc/self/task"), &closedir);
  if (!dir) return out;
  while (const dirent* e = readdir(dir.get())) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(std::string("/proc/self/task/") + e->d_name + "/comm");
    std::string name;
    if (!std::getline(f, name) || name != comm) continue;
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    sched_param sp{};
    const int policy = sched_getscheduler(tid);
    sched_getparam(tid, &sp);
    out.emplace_back(policy, sp.sched_priority);
  }
  return out;
}
// threads_named(comm), waiting up to 5 s for one to exist: a Cyclone thread names itself once
// it runs, a moment after the participant is created.
std::vector<std::pair<int, int>> wait_threads_named(const std::string& comm) {
  const auto until = std::chrono::steady_clock::now() + 5s;
  auto t = threads_named(comm);
  while (t.empty() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
    t = threads_named(comm);
  }
  return t;
}
}  // namespace

TEST(CycloneRealtime, AParticipantMadeAtFifoPutsItsHousekeepingTwoBelow) {
  sched_param rt{};
  rt.sched_priority = 20;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt); e != 0)
    GTEST_SKIP() << "SCHED_FIFO refused here (" << std::strerror(e) << "): needs CAP_SYS_NICE";
  {
    fjm::cyclone::Participant p(test_domain(), "file://" FJM_CYCLONE_CONFIG);
    const sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);  // this test's thread only
    for (const char* name : {"tev", "gc", "dq.builtins"}) {
      const auto t = wait_threads_named(name);
      ASSERT_EQ(t.size(), 1u) << name;
      EXPECT_EQ(t[0].first, SCHED_FIFO) << name;
      EXPECT_EQ(t[0].second, 18) << name;
    }
    const auto uc = wait_threads_named("recvUC");
    ASSERT_EQ(uc.size(), 1u);
    EXPECT_EQ(uc[0], std::make_pair(int(SCHED_FIFO), 20));  // the receive thread inherits 20
  }
  // Under normal scheduling nothing is lowered or raised: every thread inherits SCHED_OTHER.
  fjm::cyclone::Participant q(test_domain(), "file://" FJM_CYCLONE_CONFIG);
  const auto t = wait_threads_named("tev");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].first, SCHED_OTHER);
}

// ---- the converters fastddsgen C++ <-> idlc C ----

namespace {
template <class T>
T through_c(const T& cpp) {
  typename fc::CType<T>::type c;
  std::memset(&c, 0x5a, sizeof c);  // every field must be written by to_c
  fc::to_c(cpp, c);
  T back;
  fc::from_c(c, back);
  return back;
}
}  // namespace

TEST(CycloneConvert, EveryTypeRoundTripsThroughItsCType) {
  const std::string run64(64, 'r');  // string<64> at its bound
  fjm::TrialCommand tc;
  tc.run_id(run64);
  tc.iteration(-3);
  tc.attempt(0xfffffffeu);
  tc.command(fjm::TRIAL_STOP);
  tc.initial_state({1e-310, -0.0, 3.5, -1e300});
  tc.n_ticks(30000);
  tc.dt(2e-4);
  EXPECT_TRUE(through_c(tc) == tc);
  EXPECT_EQ(through_c(tc).run_id().to_string(), run64);

  fjm::PlantState ps = make_state();
  ps.attempt(7);
  EXPECT_TRUE(through_c(ps) == ps);

  fjm::ControlCommand cc;
  cc.run_id("x");
  cc.attempt(123456789u);
  cc.tick(5000);
  cc.u(-0.1);
  EXPECT_TRUE(through_c(cc) == cc);

  fjm::TrackingError te;
  te.run_id("");  // empty string
  te.iteration(1);
  te.tick(2);
  te.t(3);
  te.y_d(4);
  te.x1(5);
  te.e1(6);
  te.e_r(7);
  te.eps1(8);
  te.s(9);
  te.lower(10);
  te.upper(11);
  te.u(12);
  te.u_sat(13);
  EXPECT_TRUE(through_c(te) == te);

  fjm::IterationSummary is;
  is.run_id("run");
  is.iteration(8);
  is.J(0.1);
  is.max_abs_e1_after_Ts(0.2);
  is.violated(true);
  is.abort_tick(77);
  is.delta_T(0.3);
  for (int i = 0; i < 11; ++i) is.theta_T()[i] = -i * 0.7;
  is.wall_time_s(1.5);
  is.ticks(30001);
  EXPECT_TRUE(through_c(is) == is);

  // Sequences at their bounds (theta 5500, delta 500, model 8) and empty.
  fjm::LearningChunk lc = make_chunk(500);
  lc.model(std::vector<double>(std::size_t(fjm::MODEL_DIM), -0.125));
  EXPECT_TRUE(through_c(lc) == lc);
  EXPECT_EQ(through_c(lc).theta().size(), 5500u);
  fjm::LearningChunk empty;
  EXPECT_TRUE(through_c(empty) == empty);

  fjm::LearningCommitted lm;
  lm.run_id(run64);
  lm.iteration(4);
  lm.samples(5001);
  lm.checksum(0xfedcba9876543210ULL);
  lm.ok(false);
  lm.message(std::string(256, 'm'));  // string<256> at its bound
  EXPECT_TRUE(through_c(lm) == lm);

  fjm::ResumeRequest rq;
  rq.run_id("run");
  rq.scenario_hash("0123456789abcdef0123456789abcdef");
  rq.new_run(true);
  rq.request_id(0x1122334455667788ULL);
  rq.scenario_yaml(std::string(100000, 'y') + "\n");  // unbounded
  EXPECT_TRUE(through_c(rq) == rq);

  fjm::ResumeReply rr;
  rr.run_id("run");
  rr.request_id(1);
  rr.status(fjm::RESUME_RESUME);
  rr.next_iteration(3);
  rr.last_iteration(-1);
  rr.message("");
  rr.n_ticks(10001);
  EXPECT_TRUE(through_c(rr) == rr);
}

// Writes `sample` until the inbox holds one (at most 5 writes, 2 s apart); false if none arrived.
template <class W, class T, class I>
bool write_until_received(W& w, const T& sample, I& inbox) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    if (!w.write(sample)) return false;
    if (inbox.wait_for(1, std::chrono::seconds(2))) return true;
  }
  return false;
}

// A Cyclone participant talks to a Fast DDS one (two vendors in one process, over the network:
// Cyclone's loopback configuration and Fast DDS's default profile).
TEST(TransportMixed, PlantStateFromCycloneToFastDdsAndBack) {
  ft::Participant fp(test_domain(), FJM_PROFILE_FILE);
  CycloneDds::Participant cp = CycloneDds::make();
  const fjm::PlantState s = make_state();
  const std::string topic = fjm::TOPIC_PLANT_STATE;
  const ft::Qos qos = ft::qos_for_topic(topic);
  {
    Inbox<fjm::PlantState> inbox;
    FastDds::Reader<fjm::PlantState> r(fp, topic, qos, [&](const auto& x) { inbox.push(x); });
    CycloneDds::Writer<fjm::PlantState> w(cp, topic, qos);
    ASSERT_TRUE(w.wait_for_matched(10s));
    ASSERT_TRUE(r.wait_for_matched(10s));
    // The first sample written right after both sides matched was lost once in a CI run (not
    // understood yet: a discovery race between the vendors; the services repeat what is lost, and
    // services.mixed_vendor runs whole). What is tested here is the cross-vendor encoding:
    // the same sample is written again until one arrives (at most 5 times, 2 s apart).
    ASSERT_TRUE(write_until_received(w, s, inbox));
    EXPECT_TRUE(inbox.samples.front() == s);
  }
  {
    Inbox<fjm::LearningChunk> inbox;
    fjm::LearningChunk c = make_chunk(500);  // 48 kB: fragmented on the wire
    CycloneDds::Reader<fjm::LearningChunk> r(cp, fjm::TOPIC_LEARNING_CHUNK,
                                             ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK),
                                             [&](const auto& x) { inbox.push(x); });
    FastDds::Writer<fjm::LearningChunk> w(fp, fjm::TOPIC_LEARNING_CHUNK,
                                          ft::qos_for_topic(fjm::TOPIC_LEARNING_CHUNK));
    ASSERT_TRUE(w.wait_for_matched(10s));
    ASSERT_TRUE(write_until_received(w, c, inbox));
    EXPECT_TRUE(inbox.samples.front() == c);
  }
}
#endif

// --- the handshake watch (fjm/transport/handshake_watch.hpp): pure bookkeeping ---------------

TEST(HandshakeWatch, APeerIsPendingFromItsDiscoveryUntilAnAnswer) {
  using fjm::transport::HandshakeWatch;
  HandshakeWatch w;
  const auto t0 = HandshakeWatch::Clock::now();
  EXPECT_FALSE(w.oldest_pending());
  w.discovered("b", t0 + std::chrono::seconds(2));
  w.discovered("a", t0 + std::chrono::seconds(1));
  w.discovered("c", t0 + std::chrono::seconds(3));
  ASSERT_TRUE(w.oldest_pending());
  EXPECT_EQ(w.oldest_pending()->peer, "a");
  EXPECT_EQ(w.oldest_pending()->since, t0 + std::chrono::seconds(1));
  EXPECT_EQ(w.pending(), 3);
  w.authenticated("a");
  EXPECT_EQ(w.oldest_pending()->peer, "b");
  w.refused("b");  // "NOT authenticated" is an answer: not pending
  EXPECT_EQ(w.oldest_pending()->peer, "c");
  w.removed("c");
  EXPECT_FALSE(w.oldest_pending());
  EXPECT_EQ(w.pending(), 0);
}

TEST(HandshakeWatch, ARediscoveryKeepsTheFirstTimeAndAPeerOfAnotherCaIsNotCounted) {
  using fjm::transport::HandshakeWatch;
  HandshakeWatch w;
  const auto t0 = HandshakeWatch::Clock::now();
  w.discovered("a", t0);
  w.discovered("a", t0 + std::chrono::seconds(5));  // announced again: still pending since t0
  EXPECT_EQ(w.oldest_pending()->since, t0);
  w.discovered("x", t0 - std::chrono::seconds(9), /*counted=*/false);
  EXPECT_EQ(w.oldest_pending()->peer, "a");
  EXPECT_EQ(w.pending(), 1);
  w.removed("a");  // removed, then discovered again: a new handshake, pending from then
  w.discovered("a", t0 + std::chrono::seconds(7));
  EXPECT_EQ(w.oldest_pending()->since, t0 + std::chrono::seconds(7));
  w.authenticated("never-seen");  // an answer from a peer never discovered changes nothing
  EXPECT_EQ(w.pending(), 1);
}

// Without DDS-Security a participant watches nothing: never a pending handshake.
TEST(HandshakeWatch, AnUnsecuredParticipantHasNothingPending) {
  fjm::transport::Participant p(test_domain(), FJM_PROFILE_FILE);
  fjm::transport::Participant q(test_domain(), FJM_PROFILE_FILE);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // they discover each other
  EXPECT_FALSE(p.oldest_pending_handshake());
  EXPECT_FALSE(q.oldest_pending_handshake());
}

// The test processes' domain ids (tests/common/test_domain.hpp): while this process holds its id,
// another process cannot lock it; an id nobody holds (231, outside every test range) it can.
TEST(TestDomain, TwoRunningProcessesNeverShareAnId) {
  if (std::getenv("FJM_TEST_DOMAIN") != nullptr) GTEST_SKIP() << "FJM_TEST_DOMAIN chooses the id";
  const int mine = test_domain();
  ASSERT_GE(mine, 100);
  ASSERT_LT(mine, 190);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const bool got[2] = {fjm::testing::lock_test_domain(mine), fjm::testing::lock_test_domain(231)};
    _exit(write(fds[1], got, sizeof got) == static_cast<ssize_t>(sizeof got) ? 0 : 1);
  }
  bool got[2] = {true, false};
  ASSERT_EQ(read(fds[0], got, sizeof got), static_cast<ssize_t>(sizeof got));
  int status = 0;
  waitpid(child, &status, 0);
  close(fds[0]);
  close(fds[1]);
  EXPECT_FALSE(got[0]) << "another process locked id " << mine << " while this one holds it";
  EXPECT_TRUE(got[1]) << "a free id could not be locked";
}
