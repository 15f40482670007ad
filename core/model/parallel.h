#pragma once
/// The `parallel` schedule of Alg. 1 / Alg. 4: rounds of two colours, local termination.
///
/// Sensors are coloured by their place on the chain (even, odd: neighbours never share a colour).
/// In round r the sensors of colour r mod 2 take a turn, each from what it knew when the round
/// began; the others keep still. A turn moves the sensor, then its waypoints in ascending x (each
/// seeing the moves before it: the waypoints move with their owner), and feeds the sensor's own
/// term of the objective (local_objective) to its own ConvergenceRule. There is no global token
/// and no global objective: a sensor only knows its neighbours' depths and their state.
///
///   state  | at its turn                                              | next
///   -------|----------------------------------------------------------|-------
///   Active | move; the rule says converged (or max_iterations turns)  | Quiet
///   Quiet  | its term, with the latest news, differs from the one it  | Active (moves in this turn)
///          | went quiet with by more than `tolerance` (not after      |
///          | max_iterations turns)                                    |
///   Quiet  | neither chain neighbour is Active, as far as it knows    | Final
///   Final  | nothing: its depths are settled (the robot may take its  | Final
///          | waypoints)                                               |
///
/// Final needs only the neighbours' news, so the network settles a constant number of rounds
/// after its last sensor went quiet, whatever its size; a neighbour may still wake later (its
/// own neighbour's news), and the Final sensor then stays where it is. The network has finished
/// when every sensor is Final.
///
/// ParallelSensor is one sensor's share, with no notion of a channel: the in-process reference
/// (run_parallel) tells every sensor every other's news at the end of each round, as an ideal
/// channel does; the TDMA agent (core/protocols) tells it what its modem received.

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/model/adaptive.h"

namespace aquapath::core {

/// Where a sensor is in the parallel controller (the table above).
enum class QuietState : std::uint8_t { kActive = 0, kQuiet = 1, kFinal = 2 };

/// The colour of the sensor at `index` on the chain (ascending x): the rounds it moves in.
inline int colour_of(size_t index) { return static_cast<int>(index % 2); }

/// One sensor's share of the parallel controller: its table of what it knows, its rule, its state.
class ParallelSensor {
 public:
  /// `hoods` and `shares` as make_neighbourhoods / make_shares build them for `initial`; all
  /// references must outlive the sensor.
  ParallelSensor(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                 const Layout& initial, const std::vector<Neighbourhood>& hoods, const std::vector<SensorShare>& shares,
                 size_t index);

  /// What one turn did.
  struct Turn {
    double largest_move_m = 0.0;  ///< largest |Δz| of its nodes
    bool state_changed = false;   ///< its QuietState changed
  };
  /// Its turn in a round of its colour (see the table above), from what it knows now.
  Turn take_turn();

  /// News of node k (a node it does not own): the depth its owner (or a relay) sent.
  void learn_depth(size_t k, double z_m);
  /// News of sensor s's state.
  void learn_state(size_t s, QuietState state);
  /// A restarted sensor (docs/faults.md, "restart"): its own depth is where its winch stopped.
  void set_own_depth(double z_m) { depth_[index_] = z_m; }
  /// The chain re-linked (docs/faults.md): `lost` marks the sensors gone, `hoods` and `shares`
  /// (NetworkPlan::relinked's, outliving the sensor) give each live sensor its new neighbourhood,
  /// slab and waypoints; its neighbours on the chain are the nearest live sensors. It moves the
  /// nodes it moved before (own_nodes()); the waypoints it adopted count in its term at the depth
  /// it knows for them (its TDMA slot holds its own nodes' news only). Its state is kept (a Quiet
  /// sensor whose term changed works again). A sensor whose chain neighbours changed re-opens:
  /// it becomes Active (Final included) with a fresh rule (min_iterations from this turn) and
  /// fresh step caps, unless it has taken max_iterations turns.
  void relink(const std::vector<Neighbourhood>& hoods, const std::vector<SensorShare>& shares,
              const std::vector<bool>& lost);
  /// A loss was found in the network (docs/faults.md, "the loss wave"): it adapts again from the
  /// deployment plan. Its own nodes go back to their planned depths (its waypoints only if they are
  /// not frozen: the robot has those) and it re-opens as relink() does (Active, a fresh rule from
  /// this turn, fresh step caps), unless fewer than min_iterations + patience of its
  /// max_iterations turns are left (it could not converge again: it keeps its layout, re-opened by
  /// relink() if its neighbours changed). What it knows of the other nodes is kept (their owners'
  /// frames bring the news).
  void restart_from_plan();
  /// The objective's normalization from now on: after a loss, the live layout's (docs/faults.md,
  /// "the loss wave").
  void set_normalization(const Normalization& norm) { norm_ = norm; }
  const Normalization& normalization() const { return norm_; }
  /// It has handed its waypoints to the robot (docs/faults.md, "after Final"): from now on it
  /// moves itself only (a re-link included); its waypoints, adopted ones too, stay where they are.
  void freeze_waypoints();
  bool waypoints_frozen() const { return frozen_; }
  /// The nearest live sensor before / after it on the chain (none: it is the first / last).
  std::optional<size_t> live_prev() const;
  std::optional<size_t> live_next() const;

  size_t index() const { return index_; }
  QuietState state() const { return state_; }
  /// The depth it knows for node k (its own: exact).
  double depth(size_t k) const { return depth_[k]; }
  /// The state it knows for sensor s (its own: exact).
  QuietState known_state(size_t s) const { return s == index_ ? state_ : states_[s]; }
  /// The nodes it owns: itself, then its waypoints (node indices, ascending).
  const std::vector<size_t>& own_nodes() const { return own_; }
  /// Turns taken so far.
  int turns() const { return turns_; }
  /// The turn at which it became Final (0: not yet).
  int final_turn() const { return final_turn_; }
  /// It went quiet by the rule, not because it reached max_iterations turns.
  bool converged() const { return converged_; }
  /// Its term of the objective after each turn it moved in.
  const std::vector<double>& terms() const { return terms_; }
  /// Times it re-opened (relink(), restart_from_plan(); a loss its chain neighbour found counts twice).
  int reopened() const { return reopened_; }

 private:
  double move(size_t k);
  double term() const;
  /// Adapts again from this turn: Active, a fresh rule (min_iterations counted from here) and
  /// fresh step caps (relink(), restart_from_plan()).
  void reopen();

  const SensingObjective& objective_;
  const AdaptiveParams& params_;
  Normalization norm_;
  const Layout& initial_;
  const std::vector<Neighbourhood>* hoods_;
  const std::vector<SensorShare>* shares_;
  size_t index_;
  std::vector<bool> lost_;  // per sensor: gone (relink)
  std::vector<size_t> own_;
  std::vector<double> cap_;         // per own node: its step cap
  std::vector<double> last_step_;   // per own node: its last non-zero step
  std::vector<double> depth_;       // every node, as known
  std::vector<QuietState> states_;  // every sensor, as known
  QuietState state_ = QuietState::kActive;
  ConvergenceRule rule_;
  int rule_from_ = 0;  // its turns before the rule's re-opening (relink): the rule counts from here
  int reopened_ = 0;
  bool frozen_ = false;      // freeze_waypoints()
  double quiet_term_ = 0.0;  // its term when it went quiet
  int turns_ = 0;
  int final_turn_ = 0;
  bool converged_ = false;
  std::vector<double> terms_;
};

/// What run_parallel adds to an AdaptiveResult.
struct ParallelRounds {
  int rounds = 0;                  ///< rounds until every sensor was Final (or the cap)
  std::vector<int> sensor_rounds;  ///< per sensor: the round in which it became Final (0: never)
};

/// The parallel schedule in-process over an ideal channel: every sensor hears every turn of a
/// round at the round's end. history has one record per round (iteration = round); `iterations`
/// is the rounds until every sensor was Final; `converged` that every sensor went quiet by its
/// rule (not by reaching max_iterations turns).
/// Stops at 2·max_iterations + 4 rounds at the latest (every sensor is Quiet after
/// max_iterations turns and Final at its next turn).
AdaptiveResult run_parallel(const SensingObjective& objective, const Layout& initial, const AdaptiveParams& params,
                            const Normalization& norm, const std::function<void(const IterationRecord&)>& progress,
                            bool record_posterior, ParallelRounds* rounds = nullptr);

}  // namespace aquapath::core
