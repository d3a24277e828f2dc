// The port of a service node: how the service logic (PlantNode, ControllerNode, MemoryNode)
// talks to the world. A node publishes through Outbox<T>, asks how many peers are matched on a
// topic through Link, and is fed events (samples, timer ticks with the current time) by whoever
// owns it: the DDS wiring of a service program (fjm/app/dds_ports.hpp in common/app) or a test double
// (fjm/nodes/testing.hpp), the way ros2_control's ControllerManager is driven by
// ros2_control_node.cpp and Drake's systems by a simulator.
//
// Nodes are not thread-safe: the owner serialises every call into a node (one mutex, or one
// thread). Nodes never sleep and never wait; time comes in as an argument.
#pragma once

#include <chrono>
#include <optional>

namespace fjm::nodes {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

// One end of a topic: the number of matched peers (readers for a writer, writers for a reader).
class Link {
 public:
  virtual ~Link() = default;
  virtual int matched() const = 0;
};

// An outgoing topic.
template <class T>
class Outbox : public Link {
 public:
  // false: the sample could not be written (the node logs it).
  virtual bool publish(const T& sample) = 0;
};

// The DDS-Security handshakes of the node's participant with its peers: when the peer
// discovered longest ago that has neither authenticated nor been refused was discovered (none:
// nothing pending, or no security).
class Handshakes {
 public:
  virtual ~Handshakes() = default;
  virtual std::optional<TimePoint> oldest_pending() const = 0;
};

}  // namespace fjm::nodes
