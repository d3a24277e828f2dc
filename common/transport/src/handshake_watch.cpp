#include "fjm/transport/handshake_watch.hpp"

namespace fjm::transport {

void HandshakeWatch::discovered(const std::string& peer, Clock::time_point at, bool counted) {
  if (!counted) return;
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.emplace(peer, at);  // discovered again (without a removal): the first time counts
}

void HandshakeWatch::authenticated(const std::string& peer) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.erase(peer);
}

void HandshakeWatch::refused(const std::string& peer) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.erase(peer);
}

void HandshakeWatch::removed(const std::string& peer) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.erase(peer);
}

std::optional<HandshakeWatch::Pending> HandshakeWatch::oldest_pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Pending> out;
  for (const auto& [peer, since] : pending_)
    if (!out || since < out->since) out = Pending{peer, since};
  return out;
}

int HandshakeWatch::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(pending_.size());
}

}  // namespace fjm::transport
