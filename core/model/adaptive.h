#pragma once
/// The decentralized depth controllers: Algorithm 1 (sensors only, §3.3) and Algorithm 4
/// (ADAPTIVE_PATH: sensors and robot waypoints, §4.4), with the errata of DESIGN.md applied.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/interval.h"
#include "core/model/layout.h"
#include "core/model/objective.h"

namespace aquapath::core {

/// Order in which nodes move within one iteration.
enum class Schedule {
  kSequential,   ///< one after another, each seeing the moves before it (Alg. 4 line 37)
  kSynchronous,  ///< all from the same previous state, as a network in rounds does
  kParallel,     ///< rounds of two colours, local termination (core/model/parallel.h)
};

/// Parameters of Alg. 1 / Alg. 4 (SCENARIO.md `adaptive`).
struct AdaptiveParams {
  double alpha = 0.1;       ///< weight of the path cost, eq. 4.23, in [0, 1]
  double k = 2000.0;        ///< controller gain, eq. 3.9
  int hops = 1;             ///< neighbourhood size (§4.4.8)
  double max_step_m = 2.0;  ///< per-iteration step cap (§5.4)
  int min_iterations = 20;  ///< the thesis' threshold_lim as chapter 5 uses it
  int patience = 5;         ///< the thesis' turns_lim
  double tolerance = 1e-5;  ///< quiet when H^R improves its best by at most this (normalized)
  int max_iterations = 300;
  Schedule schedule = Schedule::kSequential;
  int heartbeat_rounds = 5;    ///< parallel: a silent sensor still transmits at least every this many turns
  double slot_guard_s = 0.05;  ///< parallel: TDMA slot guard beyond air time and propagation
  /// parallel: a neighbour not known Final and unheard for (lost_after_heartbeats · (heartbeat_rounds
  /// + 1) + 1) cycles is lost (docs/faults.md); the robot gives up on a sensor after this many queries
  int lost_after_heartbeats = 5;
};

/// What validate(AdaptiveParams) accepts, field by field; the scenario key table documents these.
/// The iteration counts fit the wire's 16-bit iteration field.
namespace adaptive_limits {
inline constexpr Interval kAlpha = Interval::closed(0.0, 1.0);                   ///< alpha
inline constexpr Interval kK = Interval::above(0.0);                             ///< k
inline constexpr Interval kHops = Interval::closed(1.0, 100000.0);               ///< hops
inline constexpr Interval kMaxStep_m = Interval::above(0.0);                     ///< max_step_m
inline constexpr Interval kMinIterations = Interval::closed(0.0, 65535.0);       ///< min_iterations
inline constexpr Interval kPatience = Interval::closed(1.0, 1000000.0);          ///< patience
inline constexpr Interval kTolerance = Interval::at_least(0.0);                  ///< tolerance
inline constexpr Interval kMaxIterations = Interval::closed(1.0, 65535.0);       ///< max_iterations
inline constexpr Interval kHeartbeatRounds = Interval::closed(1.0, 65535.0);     ///< heartbeat_rounds
inline constexpr Interval kSlotGuard_s = Interval::closed(1e-3, 3600.0);         ///< slot_guard_s
inline constexpr Interval kLostAfterHeartbeats = Interval::closed(1.0, 1000.0);  ///< lost_after_heartbeats
}  // namespace adaptive_limits

/// The first field of `params` that cannot be used (name, value, what is accepted), or nullopt.
std::optional<FieldError> validate(const AdaptiveParams& params);

/// The convergence rule (erratum 6). An iteration is quiet when it did not improve the best
/// normalized objective so far by more than `tolerance` (a steady state and a limit cycle of
/// capped steps are both quiet); the run has converged after `patience` consecutive quiet
/// iterations once at least `min_iterations` were made; it stops unconverged at
/// `max_iterations`. Thesis names: threshold_lim → min_iterations, turns_lim → patience.
class ConvergenceRule {
 public:
  explicit ConvergenceRule(const AdaptiveParams& params) : params_(params) {}
  /// Feed the objective after iteration `iteration` (1-based); true when converged.
  bool update(int iteration, double objective);
  int quiet_count() const { return quiet_; }

 private:
  AdaptiveParams params_;
  bool has_best_ = false;
  double best_ = 0.0;
  int quiet_ = 0;
};

/// One iteration's state, for the report and the figures.
struct IterationRecord {
  int iteration = 0;            ///< 0 = the initial layout
  double objective = 0.0;       ///< H^R, eq. 4.23 (normalized)
  double sensing = 0.0;         ///< H, eq. 4.1 (raw)
  double path_cost_m = 0.0;     ///< P, eq. 4.3
  double largest_move_m = 0.0;  ///< largest |Δz| of any node in the iteration
  double posterior = 0.0;       ///< mean posterior error of sensors + waypoints
};

/// A loss the reference run enacts before an iteration (a crash at_iteration, docs/faults.md): the
/// chain re-linked round the sensors `lost` marks (every loss so far), as AdaptiveController::relink
/// takes it.
struct ChainRelink {
  int at_iteration = 0;
  std::vector<bool> lost;
  std::vector<Neighbourhood> hoods;
  std::vector<SensorShare> shares;
};

/// The layout without the sensors `lost` marks (the waypoints all kept).
Layout without_lost(const Layout& layout, const std::vector<bool>& lost);

/// What a run of the controller produced.
struct AdaptiveResult {
  Layout initial;
  Layout final;            ///< every sensor; a lost one where it was when it was lost
  std::vector<bool> lost;  ///< per sensor: lost at a relink (empty: none)
  bool converged = false;
  int iterations = 0;
  Normalization normalization;
  std::vector<IterationRecord> history;
};

/// The normalization references for a layout's x positions (erratum 10): see adaptive.cpp.
Normalization make_normalization(const SensingObjective& objective, const Layout& layout);

/// H^R = (1 − α) H̄ + α P̄, eq. 4.23.
double combined_objective(const SensingObjective& objective, const Normalization& norm, double alpha,
                          const Layout& layout, double* sensing = nullptr, double* path_m = nullptr);

/// dH^R/dz of one node, eq. 4.26 (arguments as for depth_step).
double combined_gradient_z(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                           const std::vector<Point>& known, size_t self, double x_lo_m, double x_hi_m, bool is_waypoint,
                           const std::vector<Point>& chain);

/// One node's move (UPDATEDEPTH, Alg. 4 lines 47-72 with eq. 4.8, 4.12, 4.26):
/// Δz = clip(−k · dH^R/dz, ±max_step). `known` are the positions the node knows (itself at
/// `self`), integrated over [x_lo_m, x_hi_m); `chain` holds, for a waypoint, the positions of its
/// chain neighbours (empty for a sensor, whose path-cost gradient is 0).
double depth_step(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                  const std::vector<Point>& known, size_t self, double x_lo_m, double x_hi_m, bool is_waypoint,
                  const std::vector<Point>& chain);

/// One sensor's term of the sweep objective: (1 − α) H̄ over its slab with what it knows, plus
/// α P̄ of the chain segments starting at its waypoints (`pairs`: (waypoint, next waypoint)).
double local_objective(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                       const std::vector<Point>& known, double slab_lo_m, double slab_hi_m,
                       const std::vector<std::pair<Point, Point>>& pairs);
/// Adds a sensor's term to the sum the token carries (float32 on the wire, rounded at every hop).
inline float accumulate_objective(float partial, double term) {
  return static_cast<float>(static_cast<double>(partial) + term);
}
/// The sweep objective from the sum the last sensor holds: H^R with the constant offsets.
double finish_objective(float partial, const AdaptiveParams& params, const Normalization& norm);

/// Alg. 4 in-process, one iteration at a time: every node moves once (UPDATEDEPTH), in the
/// schedule's order, each with its own neighbourhood's knowledge.
class AdaptiveController {
 public:
  /// Throws std::invalid_argument naming the field when validate(params) fails.
  AdaptiveController(const SensingObjective& objective, const Layout& initial, const AdaptiveParams& params,
                     const Normalization& norm);
  /// What one iteration did.
  struct Step {
    double largest_move_m = 0.0;   ///< largest |Δz| of any node
    double sweep_objective = 0.0;  ///< the objective the convergence rule reads (local sums)
  };
  /// Moves every node once in the order a token visits a chain of sensors: out along the
  /// sensors in ascending x (each moves itself), then back (each moves its waypoints in
  /// descending x and adds its term of the sweep objective). The thesis' Alg. 4 line 37 moves
  /// the waypoints in ascending x, which on a chain costs a token return of N - 1 frames per
  /// iteration. Depths are quantized to the wire's 1 cm after every move, so the in-process
  /// controller and the network compute on the same values.
  Step iterate();
  /// The chain re-linked round lost sensors (a crash at an iteration, docs/faults.md): `hoods` per
  /// node and `shares` per sensor as NetworkPlan::relinked gives them, node indices unchanged. From
  /// the next iteration on the sensors `lost` marks neither move nor add a term; their waypoints
  /// move with the sensors that adopted them, from where they are.
  /// The objective's normalization becomes the live layout's (the lost sensors left out), as the
  /// missing-sensor run's and the network's (SensorAgent::relink).
  void relink(std::vector<Neighbourhood> hoods, std::vector<SensorShare> shares, std::vector<bool> lost);
  /// After the sweep that re-linked: every live sensor goes back to its initial depth and so do
  /// the waypoints it owns, as the network's restart on the token chain does
  /// (SensorAgent::restart_from_plan, docs/faults.md).
  void restart_from_plan();
  /// The normalization the controller steps and sums with (relink's after a loss).
  const Normalization& normalization() const { return norm_; }
  /// Per sensor: lost (relink); empty when nothing was lost.
  const std::vector<bool>& lost() const { return lost_; }
  const Layout& layout() const { return layout_; }
  const std::vector<Neighbourhood>& neighbourhoods() const { return hoods_; }

 private:
  const SensingObjective& objective_;
  AdaptiveParams params_;
  Normalization norm_;
  Layout layout_;
  Layout initial_;  // layout_ at the start (quantized): restart_from_plan's depths
  Layout before_;
  std::vector<Neighbourhood> hoods_;
  std::vector<SensorShare> shares_;
  std::vector<bool> lost_;
  std::vector<Point> known_;
  std::vector<Point> chain_;
  double move(size_t k);
  double share_term(size_t s);
};

/// Runs Alg. 4 (with no waypoints and α = 0 it is Alg. 1) to convergence in-process (the
/// parallel schedule: run_parallel, core/model/parallel.h).
/// `progress` (may be empty) is called after every iteration. Each of `relinks` (ascending
/// at_iteration) re-links the chain before its iteration and re-opens the convergence test, as the
/// token chain does when it finds a loss (that iteration not judged, min_iterations counted from the
/// next); the
/// objective and posterior of the history leave the lost sensors out from then on.
AdaptiveResult run_adaptive(const SensingObjective& objective, const Layout& initial, const AdaptiveParams& params,
                            const Normalization& norm, const std::function<void(const IterationRecord&)>& progress = {},
                            bool record_posterior = true, const std::vector<ChainRelink>& relinks = {});

}  // namespace aquapath::core
