#pragma once
/// One anchored sensor under `adaptive.schedule: parallel`: its ParallelSensor (core/model/parallel.h)
/// on the spatial-reuse TDMA schedule of the plan (TdmaSchedule), with no token and no global
/// objective. It takes its turn when a round of its colour begins, from what it has heard, and
/// transmits in its own slot of that round:
///
///   event                        | action
///   -----------------------------|------------------------------------------------------------
///   round of its colour begins   | take_turn(); pick this round's frame (below); arm the slot
///                                | timer (or send now in slot 0); arm the next round
///   slot timer                   | send the frame picked for this round
///   DepthUpdate of a neighbour   | learn its nodes' depths (first-hand news wins over relayed)
///                                | and its state; named in its token_to while Final: repeat
///                                | its own Final once
///   RobotQuery (want waypoints)  | Final: hand its waypoints over in its next slot; else an
///                                | Ack in its next slot (here, not settled: ask again)
///   RobotQuery, want 2 (notice)  | first: the robot gave up on the sensor before it: re-link
///                                | past it, take all its waypoints, re-open; then as above
///   winch timer                  | the sensor reached its commanded depth
///
/// The frame of a round, at most one: its DepthUpdate (phase = its state) when its depths, the
/// depths it relays or its state changed since its last one (event-triggered: an unchanged
/// sensor keeps its slot silent), else the robot's hand-off when one is due, else the Ack of a
/// query it cannot answer yet, else a heartbeat
/// (the same DepthUpdate) when it has been silent for heartbeat_rounds turns, else nothing. A
/// Final sensor whose chain neighbours are known to be Final sends no heartbeats: nobody waits
/// for its news any more; until then its frames name in token_to a neighbour whose Final it has
/// not heard (the parallel schedule has no token). ADAPTIVE: the first sensor hands the robot its waypoints unasked
/// when it becomes Final. Done: Final, its neighbours known Final, nothing left to send, the winch at rest.
///
/// Faults (docs/faults.md): at each of its rounds it looks at its chain neighbours (the nearest
/// live sensors before and after it). One it does not know Final, and has not heard for
/// lost_after_s(), is lost: it re-links the chain round it (NetworkPlan::relinked, the same as
/// the sequential chain): its neighbours become neighbours, the nearest live sensor adopts its
/// waypoints, and termination waits for the new neighbours only. Every neighbour of a lost sensor
/// finds it so itself (nothing is relayed), and a frame from a sensor it found lost (a silent
/// window that ended) re-links it back in: the sensor rejoins. A sensor that has heard nobody at
/// all (it is the one cut off, or alone) waits three times as long before it declares anyone lost.
/// A restarted sensor (restarted()) names itself in token_to until it is Final (a join); who hears
/// one takes it back, owning no waypoints (NetworkPlan::relinked's `restarted`).
/// After the robot's notice, the told sensor names the lost sensor in token_to until it is Final;
/// a chain neighbour of the named sensor that hears it re-links past it too (its waypoints go to
/// the sender). A sensor that has handed its waypoints moves itself only from then on.
/// The loss wave: a sensor that finds a loss (any of the above) restarts its adaptation from the
/// plan (ParallelSensor::restart_from_plan) and counts it; its DepthUpdates carry the count of
/// losses it knows of in `iteration` (0, as without faults, until it knows of one). A sensor that
/// hears a higher count than its own restarts from the plan too and takes that count, so the whole
/// chain adapts again without the lost sensor, as the missing-sensor run does (docs/faults.md).
/// A sensor that knows which sensors are lost (it found them, was told, or heard them named) uses
/// the live layout's normalization from then on. A sensor that knows of a loss names one lost
/// sensor in each of its DepthUpdates (objective_partial, in rotation: 0 without faults), and who
/// hears a name it did not know takes the live layout's normalization too (its plan stays). The count saturates at
/// NetworkPlan::max_wire_iteration() (what the packed codec carries, so that both codecs agree); a frame with more is
/// refused. A sensor that heard nobody for a while re-links without a wave (it is more likely the one cut off), and one
/// without min_iterations + patience turns left does not restart.

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/model/parallel.h"
#include "core/net/agent.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

/// A sensor on the parallel schedule (see above).
class ParallelSensorAgent : public Agent {
 public:
  ParallelSensorAgent(const NetworkPlan& plan, size_t index) : ParallelSensorAgent(plan, index, nullptr) {}
  /// A sensor that restarts after a crash (docs/faults.md, "restart"): a fresh agent at its
  /// anchored x and the depth `depth_m` its winch stopped at, with no memory of the protocol. It
  /// owns no waypoints (the sensors that adopted them keep them: NetworkPlan::relinked's
  /// `restarted`), starts at its colour's next round, announces itself (a join: its DepthUpdates
  /// name itself as token_to until it is Final) and takes no turn before it has heard each of its
  /// chain neighbours.
  static std::unique_ptr<ParallelSensorAgent> restarted(const NetworkPlan& plan, size_t index, double depth_m);
  NodeId id() const override { return base_.sensor_id(index_); }
  Point position(SimTime t) const override { return motion().at(t); }
  Motion motion() const override;
  void on_start(AgentContext& ctx) override;
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t id, AgentContext& ctx) override;
  bool done() const override;

  const ParallelSensor& logic() const { return logic_; }
  /// The round in which it became Final (0: not yet).
  int final_round() const { return final_round_; }
  SimTime final_at() const { return final_at_; }
  int rejected() const { return rejected_; }
  /// The sensors it found lost (and when), in the order it found them; a sensor that rejoined
  /// stays listed.
  const std::vector<std::pair<NodeId, SimTime>>& lost() const { return lost_at_; }
  /// It had the robot's notice (RobotQuery.want = 2: the robot gave up on the sensor before it).
  bool told() const { return told_; }
  /// It handed its waypoints to the robot (they are frozen since: ParallelSensor::freeze_waypoints).
  bool handed() const { return handed_; }
  /// It is a restarted sensor (see restarted()).
  bool rejoined() const { return restarted_[index_]; }
  /// The sensors it knows restarted (it heard their join), itself included if it is one.
  const std::vector<bool>& restarted_sensors() const { return restarted_; }
  /// The plan as it knows it now: re-linked round the sensors it takes for lost (a replaced plan
  /// lives to the end of the callback that replaced it: RelinkablePlan).
  const NetworkPlan& plan() const { return *plan_; }
  /// How long a chain neighbour not known Final may stay unheard before it is lost:
  /// (lost_after_heartbeats · (heartbeat_rounds + 1) + 1) TDMA cycles. A sensor not settled sends
  /// a DepthUpdate at least every heartbeat_rounds of its turns (one turn a cycle) but for the
  /// turns the robot's Ack or hand-off takes; the robot asks at most every other cycle.
  static double lost_after_s(const NetworkPlan& plan);

 private:
  /// `own`: the plan it starts from (a restarted sensor's: itself restarted), null: `plan`.
  ParallelSensorAgent(const NetworkPlan& plan, size_t index, std::shared_ptr<const NetworkPlan> own);
  bool valid(const Frame& frame) const;
  void on_depth_update(const Frame& frame, const DepthUpdate& update, SimTime now);
  void take_round(AgentContext& ctx);
  std::vector<DepthEntry> entries() const;
  Frame state_frame();
  Frame handoff_frame();

  /// Looks at its chain neighbours at its round (the table's fault rule above).
  void watch_neighbours(AgentContext& ctx);
  /// Sensor s lost (true) or back (false): re-link. A loss counts for the loss wave (restart from
  /// the plan, epoch_ + 1) unless `wave` is false.
  void set_lost(size_t s, bool lost, SimTime now, bool wave = true);
  /// The loss wave: the logic adapts again from the plan (ParallelSensor::restart_from_plan).
  void restart_from_plan();
  /// Recomputes plan_ from lost_, restarted_ and given_ and re-links the logic to it.
  void relink(SimTime now);
  /// The robot's notice (RobotQuery.want = 2): it gave up on the sensor before this one.
  void on_notice(SimTime now);
  /// A frame that names a sensor the sender re-linked past on the robot's notice (`named`).
  void on_named(size_t sender, size_t named, SimTime now);
  /// A frame's name of a lost sensor (objective_partial): one it did not know joins named_.
  void on_name(size_t s, SimTime now);
  /// The next sensor it knows lost (found or named), in rotation; 0: none.
  NodeId next_name();
  /// The waypoints `from` owns in its plan now go to `to` in every later re-link (given_).
  void give_waypoints_of(size_t from, size_t to);
  /// A restarted sensor has heard each of its chain neighbours since its restart.
  bool heard_neighbours() const;

  const NetworkPlan& base_;
  RelinkablePlan plan_;  // base_, or re-linked once a sensor is lost or restarted
  std::vector<bool> lost_;
  // Sensors it heard named lost (objective_partial, docs/faults.md "the names of the lost") and
  // has not found so itself: they change its normalization only (the live layout's).
  std::vector<bool> named_;
  size_t next_name_ = 0;         // the rotation of the names its frames carry, one a frame
  std::vector<bool> restarted_;  // sensors whose join it heard (and itself, restarted): own no waypoints
  std::vector<bool> heard_;      // a restarted sensor: per sensor, heard since its restart
  // After the robot's notice (docs/faults.md, "after Final"): waypoints whose owner is decided
  // otherwise than by nearness (the robot has them from their owner, or the told sensor hands them).
  std::map<size_t, size_t> given_;
  bool told_ = false;             // it had the robot's notice
  std::optional<size_t> notice_;  // the sensor it re-linked past on the notice: named in token_to until Final
  bool handed_ = false;           // it handed its waypoints to the robot
  std::vector<size_t> marked_;    // the sensors lost_ marks, in the order it found them
  std::vector<std::pair<NodeId, SimTime>> lost_at_;
  std::vector<SimTime> heard_at_;   // per sensor: its last frame heard, or when it became a neighbour
  std::vector<bool> heard_direct_;  // per sensor: a frame of its own heard (heard_at_ is then its last)
  SimTime heard_any_at_ = 0.0;      // the last frame heard from anyone
  size_t index_;
  ParallelSensor logic_;
  std::vector<bool> direct_;  // per node: heard first-hand from its owner
  int round_ = -1;            // the current round of its colour
  int final_round_ = 0;
  SimTime final_at_ = 0.0;
  std::vector<DepthEntry> last_sent_;
  QuietState last_state_sent_ = QuietState::kActive;
  int silent_turns_ = 0;  // own rounds since its last DepthUpdate
  bool settled() const;
  NodeId waiting_for() const;
  bool repeat_final_ = false;
  bool join_due_ = false;  // a restarted sensor's first round: announce itself
  // The loss wave (docs/faults.md): the losses it knows of, found by itself or heard in a frame's
  // `iteration` (0 on this schedule without a loss); each new one restarts it from the plan.
  std::uint16_t epoch_ = 0;
  std::uint16_t epoch_sent_ = 0;
  bool epoch_heard_ = false;  // a restarted sensor: it has heard a frame since its restart
  bool handoff_due_ = false;
  std::optional<std::uint16_t> ack_due_;    // the robot's query to acknowledge (not final yet)
  std::optional<std::uint16_t> query_seq_;  // the robot's last query (a restart Acks it if its hand-off waits)
  std::optional<Frame> slot_frame_;         // to send at its slot
  Phase slot_phase_ = Phase::kSetup;
  std::uint16_t seq_ = 0;
  // the winch
  double z_from_ = 0.0, z_to_ = 0.0;
  SimTime t_cmd_ = 0.0;
  bool moving_ = false;
  int rejected_ = 0;
};

}  // namespace aquapath::core
