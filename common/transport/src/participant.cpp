#include "fjm/transport/participant.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/common/Token.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "participant_core.hpp"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace fjm::transport {

namespace {

constexpr int kMaxDomainId = 232;  // RTPS port mapping limit (ports must stay below 65536)
constexpr int kSecuredLeaseSeconds = 10;  // the shortest participant lease under DDS-Security

void check_domain(int domain_id, const std::string& what) {
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    throw TransportError(what + ": DDS domain id " + std::to_string(domain_id) +
                         " out of range 0.." + std::to_string(kMaxDomainId));
  }
}

// Fast DDS's own log (errors by default: a refused reader, a failed handshake, a bad XML file)
// goes to stderr, never to stdout: fjm-controller --json and the test programs write their
// results on stdout, and Fast DDS logs from its own thread, so its lines would interleave.
void route_fastdds_log_to_stderr() {
  static std::once_flag once;
  std::call_once(once, [] {
    fdds::Log::ClearConsumers();
    auto consumer = std::make_unique<fdds::StdoutErrConsumer>();
    consumer->stderr_threshold(fdds::Log::Kind::Info);
    fdds::Log::RegisterConsumer(std::move(consumer));
  });
}

fdds::DomainParticipantQos participant_qos(const ParticipantOptions& options) {
  route_fastdds_log_to_stderr();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const std::string& file = options.profile_file;
  if (!file.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      throw TransportError("Fast DDS XML profile file not found: '" + file + "'");
    }
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw TransportError("Fast DDS could not load the XML profile file '" + file +
                           "': not a valid Fast DDS profiles document (the Fast DDS error log "
                           "says where)");
    }
  }
  // Without this the factory's default participant QoS ignores the XML default profile.
  factory->load_profiles();

  fdds::DomainParticipantQos qos;
  if (!options.profile_name.empty()) {
    if (factory->get_participant_qos_from_profile(options.profile_name, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw TransportError("no Fast DDS participant profile named '" + options.profile_name +
                           "'" + (file.empty() ? std::string(" (no profile file given)")
                                               : " in '" + file + "'"));
    }
  } else {
    // load_profiles() copies the XML default profile into the factory only once per process:
    // re-read it, so that a file loaded after an earlier participant still takes effect.
    factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
    qos = factory->get_default_participant_qos();
  }

  if (options.udp_only) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  if (!options.name.empty()) qos.name(options.name);
  if (options.security.enabled) {
    const SecurityOptions& sec = options.security;
    auto& props = qos.properties().properties();
    auto set = [&](const std::string& name, const std::string& value) {
      props.emplace_back(name, value);
    };
    auto uri = [](const std::string& path) { return "file://" + path; };  // PKIDH.cpp wants file://
    set("dds.sec.auth.plugin", "builtin.PKI-DH");
    set("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(sec.identity_ca));
    set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(sec.certificate));
    set("dds.sec.auth.builtin.PKI-DH.private_key", uri(sec.private_key));
    set("dds.sec.access.plugin", "builtin.Access-Permissions");
    set("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(sec.permissions_ca));
    set("dds.sec.access.builtin.Access-Permissions.governance", uri(sec.governance));
    set("dds.sec.access.builtin.Access-Permissions.permissions", uri(sec.permissions));
    set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
    // A secured participant keeps a silent peer for at least kSecuredLeaseSeconds. Fast DDS 2.9
    // never authenticates again a peer it dropped (lease expired) and rediscovers under the same
    // GUID while the peer still holds their completed handshake (deploy/docs/security.md section 8):
    // the two stay unmatched for good. On a loaded host a participant busy with handshakes went
    // more than 3 s (the default profile's lease) without processing its peer's messages
    // (security.attacks), so the short lease, harmless without security (rediscovery just
    // matches again), is lengthened here. A restarted service has a new GUID: not affected.
    auto& lease = qos.wire_protocol().builtin.discovery_config.leaseDuration;
    if (lease < eprosima::fastrtps::Duration_t(kSecuredLeaseSeconds, 0))
      lease = eprosima::fastrtps::Duration_t(kSecuredLeaseSeconds, 0);
  }
  return qos;
}

// FJM_DDS_TRACE set (to anything but "" or 0): one stderr line per participant discovered,
// removed or dropped, and per authentication result (DDS-Security), with the time since
// the process started: what to read when two services do not match.
bool dds_trace_on() {
  const char* v = std::getenv("FJM_DDS_TRACE");
  return v != nullptr && *v != '\0' && std::string(v) != "0";
}

// The participant's listener: the FJM_DDS_TRACE lines (when on) and, secured, the handshake
// watch (fjm/transport/handshake_watch.hpp). `ca_sn`: this participant's identity CA subject as
// Fast DDS puts it in identity tokens ("dds.ca.sn", SecurityOptions::identity_ca_subject); a peer
// whose token names another CA is not waited for. Empty: every peer with a PKI-DH token is.
class PeerListener : public fdds::DomainParticipantListener {
 public:
  PeerListener(std::string name, bool trace, HandshakeWatch* watch, std::string ca_sn)
      : name_(std::move(name)), trace_(trace), watch_(watch), ca_sn_(std::move(ca_sn)) {}
  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using I = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (info.status == I::CHANGED_QOS_PARTICIPANT) return;  // every announcement
    const std::string peer = guid(info.info.m_guid);
    if (watch_ != nullptr) {
      if (info.status == I::DISCOVERED_PARTICIPANT) {
        space_discoveries();
        watch_->discovered(peer, HandshakeWatch::Clock::now(), counted(info.info));
      } else {
        watch_->removed(peer);
      }
    }
    if (!trace_) return;
    const char* what = info.status == I::DISCOVERED_PARTICIPANT ? "discovered"
                       : info.status == I::REMOVED_PARTICIPANT  ? "removed"
                                                                : "dropped (lease expired)";
    line(std::string("participant ") + what + " " + peer + " '" +
         info.info.m_participantName.to_string() + "'");
  }
  void onParticipantAuthentication(
      fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using A = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    const bool ok = info.status == A::AUTHORIZED_PARTICIPANT;
    const std::string peer = guid(info.guid);
    if (watch_ != nullptr) ok ? watch_->authenticated(peer) : watch_->refused(peer);
    if (trace_) line("participant " + peer + (ok ? " authenticated" : " NOT authenticated"));
  }

 private:
  // Secured, Fast DDS 2.9.1: right after this callback returns, the discovering thread matches
  // the new peer's handshake endpoints through one temporary proxy per kind that the
  // SecurityManager shares between threads (the multicast and the unicast discovery threads
  // both discover). Two peers discovered at once then race: seen here as an abort at start-up
  // ("StatelessWriter::matched_reader_add: Assertion `data.guid() != c_Guid_Unknown' failed")
  // and as handshakes that never completed (upstream replaced the temporaries by pools in
  // 2.9.2, eProsima/Fast-DDS e5fa64f). Fast DDS calls this listener under one mutex; a peer
  // discovered within kDiscoverySpacing of the previous one is held back until then, so the
  // previous thread has done its matching (a fraction of a millisecond, when it is not
  // preempted). Costs that much per peer discovered together, at start-up only.
  static constexpr std::chrono::milliseconds kDiscoverySpacing{50};
  void space_discoveries() {
    std::lock_guard<std::mutex> lock(spacing_mutex_);
    std::this_thread::sleep_until(last_discovery_ + kDiscoverySpacing);
    last_discovery_ = std::chrono::steady_clock::now();
  }
  bool counted(const eprosima::fastrtps::rtps::ParticipantProxyData& p) const {
    const std::string* sn =
        eprosima::fastrtps::rtps::DataHolderHelper::find_property_value(p.identity_token_, "dds.ca.sn");
    if (sn == nullptr) return false;  // no PKI-DH identity: refused at once, nothing to wait for
    return ca_sn_.empty() || *sn == ca_sn_;
  }
  static std::string guid(const eprosima::fastrtps::rtps::GUID_t& g) {
    std::ostringstream s;
    s << g.guidPrefix;
    return s.str();
  }
  void line(const std::string& text) {
    static const auto t0 = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "[dds-trace %8.3f %s] %s\n", t, name_.c_str(), text.c_str());
  }
  std::string name_;
  bool trace_;
  HandshakeWatch* watch_;
  std::string ca_sn_;
  std::mutex spacing_mutex_;
  std::chrono::steady_clock::time_point last_discovery_{};
};

bool is_loopback_address(const std::string& a) {
  return a.rfind("127.", 0) == 0 || a == "localhost" || a == "lo" || a == "::1";
}

bool transports_loopback_only(const fdds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports) return false;  // builtin UDPv4: every interface
  if (qos.transport().user_transports.empty()) return false;
  for (const auto& t : qos.transport().user_transports) {
    if (dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get()))
      continue;
    const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get());
    if (udp == nullptr || udp->interfaceWhiteList.empty()) return false;
    for (const auto& a : udp->interfaceWhiteList)
      if (!is_loopback_address(a)) return false;
  }
  return true;
}

bool has_shared_memory(const fdds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports) return true;  // builtin: SHM + UDPv4
  for (const auto& t : qos.transport().user_transports) {
    if (dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get()))
      return true;
  }
  return false;
}

}  // namespace

int domain_from_env_or(int def) {
  const char* value = std::getenv("FJM_DOMAIN");
  if (value == nullptr || *value == '\0') return def;
  char* end = nullptr;
  errno = 0;
  long parsed = std::strtol(value, &end, 10);
  if (errno != 0 || end == value || *end != '\0' || parsed < 0 || parsed > kMaxDomainId) {
    throw TransportError(std::string("FJM_DOMAIN='") + value +
                         "' is not a DDS domain id (an integer 0.." +
                         std::to_string(kMaxDomainId) + ")");
  }
  return static_cast<int>(parsed);
}

namespace detail {

ParticipantCore::~ParticipantCore() {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

}  // namespace detail

Participant::Participant(const ParticipantOptions& options)
    : core_(std::make_shared<detail::ParticipantCore>()) {
  check_domain(options.domain_id, "Participant");
  const fdds::DomainParticipantQos qos = participant_qos(options);
  core_->data_sharing = options.data_sharing && !options.udp_only && has_shared_memory(qos);
  core_->loopback_only = transports_loopback_only(qos);
  core_->secured = options.security.enabled;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const bool trace = dds_trace_on();
  if (trace || options.security.enabled)
    core_->listener = std::make_unique<PeerListener>(
        options.name.empty() ? "participant" : options.name, trace,
        options.security.enabled ? &core_->handshakes : nullptr,
        options.security.identity_ca_subject);
  core_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id),
                                                   qos, core_->listener.get(), fdds::StatusMask::none());
  if (core_->participant == nullptr) {
    throw TransportError("Fast DDS could not create a participant on domain " +
                         std::to_string(options.domain_id) +
                         (options.security.enabled
                              ? std::string(" with the DDS-Security plugins: Fast DDS refused "
                                            "the identity, governance or permissions files "
                                            "(its log above may say why; Fast DDS 2.9 is "
                                            "silent about some causes)")
                              : std::string(" (see the Fast DDS error log)")));
  }
  core_->publisher = core_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  core_->subscriber = core_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core_->publisher == nullptr || core_->subscriber == nullptr) {
    throw TransportError("Fast DDS could not create the publisher / subscriber");
  }
}

Participant::Participant(int domain_id, const std::string& profile_file,
                         const std::string& profile_name)
    : Participant([&] {
        ParticipantOptions o;
        o.domain_id = domain_id;
        o.profile_file = profile_file;
        o.profile_name = profile_name;
        return o;
      }()) {}

Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

int Participant::domain_id() const { return static_cast<int>(core_->participant->get_domain_id()); }
bool Participant::data_sharing() const { return core_->data_sharing; }
bool Participant::loopback_only() const { return core_->loopback_only; }
bool Participant::secured() const { return core_->secured; }
std::optional<HandshakeWatch::Pending> Participant::oldest_pending_handshake() const {
  return core_->handshakes.oldest_pending();
}
std::string Participant::name() const { return core_->participant->get_qos().name().to_string(); }
fdds::DomainParticipant* Participant::raw() const { return core_->participant; }
fdds::Publisher* Participant::publisher() const { return core_->publisher; }
fdds::Subscriber* Participant::subscriber() const { return core_->subscriber; }

fdds::Topic* Participant::topic(const std::string& topic_name, fdds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(core_->mutex);
  const std::string type_name = type.get_type_name();
  auto found = core_->topics.find(topic_name);
  if (found != core_->topics.end()) {
    if (found->second->get_type_name() != type_name) {
      throw TransportError("topic '" + topic_name + "' already has type '" +
                           found->second->get_type_name() + "', not '" + type_name + "'");
    }
    return found->second;
  }
  if (core_->participant->find_type(type_name).empty() &&
      type.register_type(core_->participant) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("Fast DDS could not register type '" + type_name + "'");
  }
  fdds::Topic* topic =
      core_->participant->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw TransportError("Fast DDS could not create topic '" + topic_name + "'");
  }
  core_->topics.emplace(topic_name, topic);
  return topic;
}

}  // namespace fjm::transport
