// Participant: RAII owner of one Fast DDS DomainParticipant (plus its publisher, subscriber and
// topics). Writers and readers share ownership of it, so destruction order does not matter.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "fjm/transport/handshake_watch.hpp"
#include "fjm/transport/qos_table.hpp"  // TransportError

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace fjm::transport {

// FJM_DOMAIN if set (0..232, else TransportError), otherwise `def`.
int domain_from_env_or(int def);

// DDS-Security (OMG DDS-Security 1.1, Fast DDS's builtin plugins): authentication
// builtin.PKI-DH, access control builtin.Access-Permissions, cryptography builtin.AES-GCM-GMAC.
// The six files of one identity (deploy/security/make-pki.sh); paths, passed as file: URIs.
struct SecurityOptions {
  bool enabled = false;
  std::string identity_ca;     // the identity CA certificate
  std::string certificate;     // this participant's certificate
  std::string private_key;     // its private key
  std::string permissions_ca;  // the permissions CA certificate
  std::string governance;      // governance.p7s (signed by the permissions CA)
  std::string permissions;     // permissions.p7s (signed by the permissions CA)
  // The identity CA's certificate revocation list (identity_crl.pem); empty: none. Fast DDS
  // refuses a peer (and this participant) whose certificate it lists.
  std::string identity_crl;
  // The identity CA's subject as peers announce it ("dds.ca.sn", fjm::security::Identity):
  // the handshake watch waits only for peers of this CA. Empty: for every peer with an identity.
  std::string identity_ca_subject;
};

struct ParticipantOptions {
  int domain_id = 0;
  // Fast DDS XML profiles file. Empty: Fast DDS defaults (and whatever Fast DDS itself loads:
  // ./DEFAULT_FASTRTPS_PROFILES.xml or $FASTRTPS_DEFAULT_PROFILES_FILE).
  std::string profile_file;
  // Participant profile in that file. Empty: the one marked is_default_profile="true".
  std::string profile_name;
  // Force UDPv4 only (no shared memory), on top of the profile: for containers / netns.
  bool udp_only = false;
  // Fast DDS data-sharing (AUTO: endpoints of one host exchange bounded samples through
  // /dev/shm whatever the transports are). Off by default: it pre-allocates each writer's whole
  // history in /dev/shm (120 MB per keep-all writer with the 200 000-sample limit, never freed
  // when a process is killed; measured here), and it was not faster than the SHM transport.
  // It is also off with udp_only or when the participant has no shared-memory transport.
  bool data_sharing = false;
  // Participant name shown to discovery tools. Empty: keep the profile's.
  std::string name;
  // DDS-Security plugins and files; off by default.
  SecurityOptions security;
};

namespace detail {
struct ParticipantCore;
}

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  explicit Participant(int domain_id, const std::string& profile_file = {},
                       const std::string& profile_name = {});
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  std::string name() const;
  // Whether this participant's writers and readers may use data-sharing (see ParticipantOptions).
  bool data_sharing() const;
  // Whether every transport of this participant stays on this host: UDPv4 restricted to
  // loopback addresses, or shared memory. False with Fast DDS's builtin transports (UDPv4 on
  // every interface), --udp-only, or any other transport.
  bool loopback_only() const;
  // Whether the DDS-Security plugins are on.
  bool secured() const;
  // Secured: the peer (of this participant's identity CA) discovered longest ago that has
  // neither authenticated nor been refused since; none without security.
  std::optional<HandshakeWatch::Pending> oldest_pending_handshake() const;
  eprosima::fastdds::dds::DomainParticipant* raw() const;
  eprosima::fastdds::dds::Publisher* publisher() const;
  eprosima::fastdds::dds::Subscriber* subscriber() const;
  // The topic `topic_name` of `type`, registering the type and creating the topic on first use.
  // TransportError if the name is already used with another type.
  eprosima::fastdds::dds::Topic* topic(const std::string& topic_name,
                                       eprosima::fastdds::dds::TypeSupport type);

  const std::shared_ptr<detail::ParticipantCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace fjm::transport
