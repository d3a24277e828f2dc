// The DDS-Security handshakes of one participant with its remote peers, as discovery and
// authentication events report them: which peers were discovered and have neither authenticated
// nor been refused since. No DDS (the Fast DDS glue feeds it from its participant listener,
// participant.cpp): unit-tested on its own.
//
// Why: Fast DDS 2.9.1 (Debian 12's) can leave a handshake hanging for good when one process
// discovers several secured participants at once (seen here: two services discovered each other
// at start-up and never authenticated, no "NOT authenticated" on either side, while each
// authenticated its other peers; suspected cause: the SecurityManager's shared temporary proxy
// data, replaced by pools upstream in 2.9.2, eProsima/Fast-DDS e5fa64f). Only a new participant
// (a new GUID, so fresh handshakes on both sides) clears it; fjm-controller does that when this
// watch reports a peer pending for too long (deploy/docs/security.md section 8).
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace fjm::transport {

class HandshakeWatch {
 public:
  using Clock = std::chrono::steady_clock;
  struct Pending {
    std::string peer;         // its GUID prefix, as the trace prints it
    Clock::time_point since;  // when it was discovered
  };

  // A remote participant discovered. `counted` false: a peer this watch does not wait for (one
  // whose identity token names another identity CA): it is never reported pending.
  void discovered(const std::string& peer, Clock::time_point at, bool counted = true);
  void authenticated(const std::string& peer);  // handshake done
  void refused(const std::string& peer);        // "NOT authenticated": an answer, not a hang
  void removed(const std::string& peer);        // removed or dropped (lease expired)
  // The peer discovered longest ago that has neither authenticated nor been refused since.
  std::optional<Pending> oldest_pending() const;
  // How many peers are pending now.
  int pending() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Clock::time_point> pending_;
};

}  // namespace fjm::transport
