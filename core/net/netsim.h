#pragma once
/// The in-process discrete-event network simulator: the agents (core/net/agent.h) over the acoustic
/// channel (core/net/channel.h), on a simulated clock. It is the reference the DDS processes match.
///
/// Determinism: events are ordered by (time, insertion sequence): of two events at the same
/// simulated time the one scheduled first runs first. on_start runs on every agent at t = 0 in
/// the order they were added. Same agents, channel and seed ⇒ the same events and ledger.
///
/// Semantics (ns-3 uan style):
/// - Modem: one per node, half duplex. send() starts the frame at once when the modem is free,
///   otherwise queues it (FIFO) to start when the previous frame ends, back to back. A frame of
///   B = payload bytes (the sizer) + frame_overhead_bytes lasts airtime_s(B); bytes_sent and
///   frames_sent are counted when it starts. The modem stamps frame.src with its node's id.
/// - Propagation: for every other node, d = distance between the sender's and the receiver's
///   positions at the start of the transmission. Out of range: no reception at all (no
///   interference either); if the frame was addressed to that node it counts as frames_lost
///   (a broadcast out of range counts nothing). In range: the reception is the transmission
///   [start, end = start + airtime] shifted by delay_s(d): [start + delay, end + delay], in that
///   order of floating-point operations, so back-to-back frames stay exactly end to end.
/// - Collisions: two receptions at one receiver whose intervals overlap (strictly: touching
///   intervals do not) both collide, addressed or not. A reception overlapping the receiver's
///   own transmission is lost to half duplex and counts as frames_collided too. With the ideal
///   channel every interval is a point, so nothing collides.
/// - Loss: at the end of an intended reception that did not collide, the channel draws a loss
///   with the probability for d (draws in event order; only intended receptions draw).
/// - Delivery: on_frame is called on the receiver at the end of the reception when frame.dst is
///   kBroadcast or its id; other receivers hear the frame (it can collide) but are not called.
///   delivered / lost / collided count once per intended reception, on the receiver.
/// - Timers: set_timer(id, delay_s ≥ 0) replaces a pending timer with the same id; cancel_timer
///   removes it. A cancelled or replaced timer does not count in events_processed.
/// - send_surface: out of band, delivered to frame.dst (every other node for kBroadcast, dropped
///   for an unknown id) as its own event at now(); not on the ledger.
/// - End: when every agent is done() and no frame is in flight (queued, on air, being received
///   or on the surface link), when the queue is empty, or before the first event later than
///   max_sim_time_s (then end_time_s = max_sim_time_s). Pending timers do not keep a run alive
///   once every agent is done.
///
/// Agents' contract: position(t) == motion().at(t), and motion() and done() change only inside
/// the agent's own callbacks (on_start, on_frame, on_timer); the simulator reads both after each
/// callback, never per event for every node.
///
/// Cost (issue 10): a transmission visits only the nodes bucketed near the sender (x buckets
/// range_m wide; every node for the ideal channel), the end condition is kept in counters, and
/// nothing of a frame outlives its last reception but the ledger's counts. A run is linear in its
/// events times the nodes in range of a sender.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/net/agent.h"
#include "core/net/channel.h"
#include "core/net/ledger.h"
#include "core/net/messages.h"

namespace aquapath::core {

/// Lookahead (issue 10 item 2): what lets the simulator tell, during a callback, which later
/// callbacks nothing pending can change any more, so that a host (the channel emulator) may hand
/// them to their agents at once. The simulator's events, their order and its results do not
/// change; it only checks, as each released callback comes, that it comes exactly as released.
///
/// A callback of node B at time e (after the current one, at T) is settled when:
/// - no new frame can reach B before it: a frame not yet on air ends its reception no earlier
///   than T + the shortest air time (the overhead alone), so e ≤ fl(T + airtime(overhead));
/// - no earlier callback of B is still unapplied (B's events stay in order: one per node at a
///   time), so no timer of B's own can come before it or cancel it;
/// - for a frame, its reception cannot collide any more: every node C that may start a
///   transmission before e (it has a callback, a queued frame or the current callback before e)
///   reaches B no earlier than e, with C's and B's distance bounded below by their x distance at T
///   less what max_x_speed_mps lets them close; and the loss draws before it are all known
///   (the channel's generator is replayed on a copy, in event order);
/// - no surface frame can come first: a callback of a `surface_senders` node closes the window
///   (it may be released, nothing after it is).
/// The bounds are checked: a callback that leaves a node's x discontinuous or faster than its
/// max_x_speed_mps, or a surface frame from a node not in surface_senders to a node with a
/// released callback, throws std::logic_error naming the node (results would no longer be exact).
struct LookaheadOptions {
  /// Fastest x motion of each node (m/s; 0: its x never changes; +infinity: unbounded, never
  /// checked, its distance to any node bounded below by 0); empty: no lookahead.
  std::function<double(NodeId)> max_x_speed_mps;
  /// Nodes whose callbacks may call send_surface (the planner).
  std::vector<NodeId> surface_senders;
};

/// A callback the simulator will make later and that nothing pending can change (see above).
struct SettledCallback {
  enum class Kind : std::uint8_t { kStart, kFrame, kTimer };
  NodeId node = 0;
  Kind kind = Kind::kStart;
  SimTime time_s = 0.0;
  std::uint32_t timer_id = 0;  ///< kTimer
  Frame frame;                 ///< kFrame
};

/// Payload bytes of a frame (the CDR size of its IDL sample); the simulator adds the overhead.
using FrameSizer = std::function<std::size_t(const Frame&)>;

/// A fault the simulator enacts on the channel (docs/faults.md). The node's agent never learns
/// of it: its peers find out by what they stop hearing.
/// - kCrash at from_s: the node's radio and agent stop for good (its pending timers, queued frames
///   and later receptions are dropped; a frame already on air finishes); it counts as done. At
///   from_s = 0 the agent does not even start.
/// - kSilent over [from_s, to_s): the radio is off (nothing sent or received, the agent's state
///   and timers kept): frames it sends are dropped before the air, frames to it count as lost.
/// - kLossBurst over [from_s, to_s) (any node): every intended reception that survived collisions
///   is also lost with `probability`, drawn from the simulator's own fault stream (seeded by
///   SimOptions::fault_seed, one draw per reception and burst, in event order).
/// - kRestart at from_s: a node crashed before then comes back as a fresh agent (SimOptions::
///   on_restart builds it, given where the node was when it crashed) that starts at from_s; a
///   node that is not crashed then is left alone. Restarts are the first events of their time,
///   after its crashes.
/// - kCrash with at_iteration = N > 0 (instead of a time): the node crashes when it would send its
///   first DepthUpdate of an iteration >= N (the token schedule's turn of sweep N): that frame and
///   the rest of the callback's frames are dropped before the air, and the node crashes at the
///   callback's end, at its time. A node that sends no such frame never crashes (from_s unused).
struct NodeFault {
  enum class Kind : std::uint8_t { kCrash, kSilent, kLossBurst, kRestart };
  Kind kind = Kind::kCrash;
  NodeId node = 0;           ///< kCrash, kSilent, kRestart
  SimTime from_s = 0.0;      ///< kCrash, kRestart: when; else the window's start
  SimTime to_s = 0.0;        ///< the window's end (excluded)
  double probability = 0.0;  ///< kLossBurst
  int at_iteration = 0;      ///< kCrash: > 0, by iteration instead of at from_s (see above)
};

/// A restart entry is valid after `faults` when its sensor's latest crash before it has no restart
/// since (a sensor may crash and restart several times; docs/faults.md, "restart").
bool restarts_after_a_crash(const std::vector<NodeFault>& faults, const NodeFault& restart);

/// Limits of a run.
struct SimOptions {
  double max_sim_time_s = 1e7;  ///< events later than this are not processed
  /// Called with an event's time before it is handled (the emulator's real-time pacing); the
  /// agents never see it.
  std::function<void(SimTime)> before_event;
  /// What the receivers of a frame get (the on-air codec's decode(encode(frame)), core/net/codec.h);
  /// empty: the frame as sent.
  std::function<Frame(const Frame&)> on_air;
  /// Faults to enact (empty: none, and the run is exactly as without this field).
  std::vector<NodeFault> faults;
  std::uint64_t fault_seed = 1;  ///< the loss bursts' stream
  /// Called when a node crashes (a kCrash fault, or a NodeGone thrown by its agent), with the
  /// simulated time: the emulator kills the node's process.
  std::function<void(NodeId, SimTime)> on_crash;
  /// Builds the fresh agent of a kRestart (the node's id, where its modem was when it crashed, the
  /// restart time); the host owns it, and it must outlive the simulator. Empty, or a null agent:
  /// the node stays crashed.
  std::function<Agent*(NodeId, Point, SimTime)> on_restart;
  /// See LookaheadOptions; without it settle() returns nothing (nor with faults:
  /// a run with faults steps one callback at a time).
  LookaheadOptions lookahead;
};

/// Why a run ended (SimResult::reason).
constexpr const char* kEndAllDone = "all_done";         ///< every agent done, nothing in flight
constexpr const char* kEndQueueEmpty = "queue_empty";   ///< nothing left to happen
constexpr const char* kEndMaxSimTime = "max_sim_time";  ///< the next event is past max_sim_time_s

/// What run() returns.
struct SimResult {
  SimTime end_time_s = 0.0;            ///< simulated time when the run ended
  bool all_done = false;               ///< every agent reported done() at the end
  std::uint64_t events_processed = 0;  ///< frame, timer and surface events handled
  std::string reason;                  ///< kEndAllDone, kEndQueueEmpty or kEndMaxSimTime
  /// Nodes that crashed, in order, with the simulated time (faults, and agents that threw NodeGone).
  std::vector<std::pair<NodeId, SimTime>> crashed;
  /// Per entry of `crashed`: the at_iteration of the fault that crashed it (0: by time, or gone).
  std::vector<int> crashed_iteration;
  /// Nodes that restarted (kRestart), in order, with the simulated time.
  std::vector<std::pair<NodeId, SimTime>> restarted;
};

/// Runs agents over an AcousticChannel on a simulated clock; implements AgentContext for each.
class NetworkSimulator {
 public:
  /// Throws std::invalid_argument for an empty sizer or a bad max_sim_time_s.
  NetworkSimulator(AcousticChannel channel, FrameSizer payload_bytes, SimOptions options = {});
  ~NetworkSimulator();
  NetworkSimulator(NetworkSimulator&&) noexcept;
  NetworkSimulator& operator=(NetworkSimulator&&) noexcept;
  NetworkSimulator(const NetworkSimulator&) = delete;
  NetworkSimulator& operator=(const NetworkSimulator&) = delete;

  /// Adds an agent the simulator owns; throws std::invalid_argument on null or a duplicate id.
  Agent& add_agent(std::unique_ptr<Agent> agent);
  /// Adds an agent owned by the caller (it must outlive the simulator); same checks.
  Agent& add_agent(Agent* agent);

  /// Runs to the end (see the header comment); once per simulator (std::logic_error otherwise).
  SimResult run();

  /// Called during a callback: the later callbacks that are settled now (LookaheadOptions) and
  /// were not returned before, in the simulator's order, at most one per node and none of the
  /// current callback's node. During the on_start calls: the on_start of every node not yet
  /// started or returned. The simulator checks each one when it comes (std::logic_error if it
  /// does not come exactly so).
  std::vector<SettledCallback> settle();

  /// The simulated time of the event being handled (or of the end of the run).
  SimTime now() const;
  /// The counts of the medium so far.
  const Ledger& ledger() const;
  /// Events queued now (frames, receptions, live timers, faults): a timer re-set or cancelled
  /// leaves none behind, so this stays bounded by what is pending.
  std::size_t queued_events() const;
  /// The channel (its generator state included).
  const AcousticChannel& channel() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquapath::core
