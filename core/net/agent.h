#pragma once
/// The event-driven agents' contract: an agent reacts to a delivered frame or a timer at a
/// simulated time and emits frames and timers. Agents never read a wall clock or sleep, so the
/// same code runs in the in-process simulator (core/net/netsim.h) and in the DDS processes.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "core/net/messages.h"

namespace aquapath::core {

/// Thrown by an agent whose host is gone (a node process killed or silent past the step timeout):
/// the simulator treats the node as crashed at the time of the event it did not answer.
class NodeGone : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seconds of simulated time.
using SimTime = double;

/// Straight-line motion: at p0 until t0, then along the segment to p1, reached at t1, then at p1.
/// An agent's position is always one of these, so a proxy of the agent in another process (the
/// channel emulator) computes exactly the same positions from the same four numbers.
struct Motion {
  SimTime t0 = 0.0;
  Point p0;
  SimTime t1 = 0.0;
  Point p1;
  Point at(SimTime t) const {
    if (t <= t0) return p0;
    if (t >= t1) return p1;
    const double f = (t - t0) / (t1 - t0);
    return {p0.x_m + f * (p1.x_m - p0.x_m), p0.z_m + f * (p1.z_m - p0.z_m)};
  }
};

/// Which part of a run a frame belongs to (ledger phases).
enum class Phase : std::uint8_t { kSetup = 0, kTraversal = 1 };

/// What an agent may do in reaction to an event; supplied by the host (simulator or process).
class AgentContext {
 public:
  virtual ~AgentContext() = default;
  /// The current simulated time.
  virtual SimTime now() const = 0;
  /// Queue a frame on this node's modem (half duplex: it waits for the modem to be free).
  virtual void send(const Frame& frame, Phase phase) = 0;
  /// A timer `id` that fires after `delay_s` (≥ 0); setting the same id again replaces it.
  virtual void set_timer(std::uint32_t id, SimTime delay_s) = 0;
  virtual void cancel_timer(std::uint32_t id) = 0;
  /// Out-of-band surface link (planner → robot before the dive): not on the acoustic ledger.
  virtual void send_surface(const Frame& frame) = 0;
};

/// A node's behaviour.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual NodeId id() const = 0;
  /// Where the node's modem is at time t (sensors move in z, the robot along its path).
  virtual Point position(SimTime t) const = 0;
  /// The motion position() follows from now on; fixed nodes stay at position(0).
  virtual Motion motion() const {
    const Point p = position(0.0);
    return {0.0, p, 0.0, p};
  }
  virtual void on_start(AgentContext& ctx) = 0;
  virtual void on_frame(const Frame& frame, AgentContext& ctx) = 0;
  virtual void on_timer(std::uint32_t id, AgentContext& ctx) = 0;
  /// True when the agent has nothing more to do (the run ends when all are done or idle).
  virtual bool done() const = 0;
};

}  // namespace aquapath::core
