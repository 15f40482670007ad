#pragma once
/// Agents in other processes. The channel emulator runs the same NetworkSimulator as
/// `--mode network`, with a RemoteAgent standing in for each node; each node process hosts its
/// real agent in an AgentHost. One event at a time, the emulator asks the node to react
/// (StepRequest) and replays the node's actions (StepReply) in the order the agent made them —
/// conservative lock-step on a virtual clock, so a distributed run computes exactly what the
/// in-process simulator computes. The transport between them is an interface: DDS in the
/// processes, a direct call in tests.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/net/agent.h"
#include "core/net/netsim.h"

namespace aquapath::core {

/// One thing an agent did in reaction to an event.
struct Action {
  enum class Kind : std::uint8_t { kSend = 0, kSurface = 1, kSetTimer = 2, kCancelTimer = 3 };
  Kind kind = Kind::kSend;
  Frame frame;                  ///< kSend, kSurface
  Phase phase = Phase::kSetup;  ///< kSend
  std::uint32_t timer_id = 0;   ///< kSetTimer, kCancelTimer
  SimTime delay_s = 0.0;        ///< kSetTimer
};

/// What the node is asked to react to.
enum class StepKind : std::uint8_t { kStart = 0, kFrame = 1, kTimer = 2 };

/// The emulator's request: one event at simulated time `time_s`.
struct StepRequest {
  NodeId node = 0;
  std::uint32_t step = 0;  ///< consecutive per node, from 1
  StepKind kind = StepKind::kStart;
  SimTime time_s = 0.0;
  std::uint32_t timer_id = 0;  ///< kTimer
  Frame frame;                 ///< kFrame (delivered on the node's modem/rx partition)
};

/// The node's answer: its actions in order, its motion from now on, whether it is done.
struct StepReply {
  NodeId node = 0;
  std::uint32_t step = 0;
  std::vector<Action> actions;
  Motion motion;
  bool done = false;
};

/// The node side: runs the real agent on each request and records what it does.
class AgentHost {
 public:
  explicit AgentHost(Agent& agent) : agent_(agent) {}
  /// Reacts to one request; never throws for a well-formed request.
  StepReply handle(const StepRequest& request);
  Agent& agent() { return agent_; }

 private:
  Agent& agent_;
};

/// How the emulator reaches a node: blocks until the node answered.
class StepTransport {
 public:
  virtual ~StepTransport() = default;
  /// Sends the request and returns the reply; throws std::runtime_error when the node is gone.
  virtual StepReply step(const StepRequest& request) = 0;
  /// Sends the request without waiting (the lookahead's windows: several nodes step at once);
  /// receive() returns its reply. By default the step is taken at send time; a node found gone
  /// then (NodeGone) is reported by receive(), when the simulator reaches that step, as a real
  /// transport finds it only when it waits for the reply.
  virtual void send(const StepRequest& request);
  /// The reply to the request sent with `step` number; throws NodeGone if the node was found gone
  /// at it, std::logic_error if none was sent.
  virtual StepReply receive(std::uint32_t step);

 private:
  std::vector<StepReply> sent_;
  std::vector<std::pair<std::uint32_t, std::string>> gone_;  ///< steps whose node was gone: why
};

/// A transport that calls the host directly (tests, and one process hosting several agents).
class LoopbackTransport : public StepTransport {
 public:
  explicit LoopbackTransport(AgentHost& host) : host_(host) {}
  StepReply step(const StepRequest& request) override { return host_.handle(request); }

 private:
  AgentHost& host_;
};

/// The distributed clock with lookahead (issue 10 item 2): when a proxy must step its node and the
/// step was not released yet, the window opens: that step and every callback the simulator calls
/// settled (NetworkSimulator::settle) are sent at once, so the nodes step in parallel; the
/// simulator then takes the replies in its own order. A released step is checked against the
/// request the simulator makes when it comes (std::logic_error if they differ).
class StepWindows {
 public:
  StepWindows(NetworkSimulator& sim, std::function<StepTransport&(NodeId)> transport)
      : sim_(sim), transport_(std::move(transport)) {}
  StepReply step(const StepRequest& request);
  std::uint64_t windows() const { return windows_; }  ///< windows opened
  std::uint64_t steps() const { return steps_; }      ///< steps sent in them
  /// Mean steps per window (0 before the first).
  double occupancy() const { return windows_ ? static_cast<double>(steps_) / static_cast<double>(windows_) : 0.0; }

 private:
  NetworkSimulator& sim_;
  std::function<StepTransport&(NodeId)> transport_;
  std::map<NodeId, StepRequest> released_;
  std::map<NodeId, std::uint32_t> last_step_;
  std::uint64_t windows_ = 0;
  std::uint64_t steps_ = 0;
};

/// The emulator side: an Agent whose behaviour lives elsewhere.
class RemoteAgent : public Agent {
 public:
  /// `windows`: steps go through the lookahead's windows (else one at a time over `transport`).
  /// `steps_before`: the steps an earlier proxy of the node took (a restarted node's process goes
  /// on with the numbering: steps still in the transport's history are not taken for its own).
  RemoteAgent(NodeId id, Motion initial, StepTransport& transport, StepWindows* windows = nullptr,
              std::uint32_t steps_before = 0)
      : id_(id), motion_(initial), transport_(transport), windows_(windows), step_(steps_before) {}
  NodeId id() const override { return id_; }
  Point position(SimTime t) const override { return motion_.at(t); }
  Motion motion() const override { return motion_; }
  void on_start(AgentContext& ctx) override { step(StepKind::kStart, 0, nullptr, ctx); }
  void on_frame(const Frame& frame, AgentContext& ctx) override { step(StepKind::kFrame, 0, &frame, ctx); }
  void on_timer(std::uint32_t id, AgentContext& ctx) override { step(StepKind::kTimer, id, nullptr, ctx); }
  bool done() const override { return done_; }
  std::uint32_t steps() const { return step_; }

 private:
  void step(StepKind kind, std::uint32_t timer_id, const Frame* frame, AgentContext& ctx);

  NodeId id_;
  Motion motion_;
  StepTransport& transport_;
  StepWindows* windows_;
  bool done_ = false;
  std::uint32_t step_ = 0;
};

}  // namespace aquapath::core
