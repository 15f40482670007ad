#include "core/model/adaptive.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/geometry/quanta.h"
#include "core/model/parallel.h"
#include "core/model/posterior.h"

namespace aquapath::core {

bool ConvergenceRule::update(int iteration, double objective) {
  if (has_best_ && objective >= best_ - params_.tolerance) {
    ++quiet_;  // no progress: an oscillation between two layouts counts as no progress too
  } else {
    quiet_ = 0;
  }
  if (!has_best_ || objective < best_) best_ = objective;
  has_best_ = true;
  return iteration >= params_.min_iterations && quiet_ >= params_.patience;
}

Normalization make_normalization(const SensingObjective& objective, const Layout& layout) {
  // Erratum 10. References from the scenario itself, not a polynomial fit over network sizes.
  //  H_max = H of every node on the straight line at mid-depth. §4.4.7 puts H's maximum at a
  //         straight layout; mid-depth is the least extreme one, so the gain does not depend on
  //         where the nodes start: k = 1000-4000 then gives capped steps while H falls by orders
  //         of magnitude from a start at 10 m, and fractions of a metre near the optimum. (The
  //         line at z = 0 would freeze every node after one step; H of the initial layout makes
  //         the gain collapse with H, which freezes a network drawn to a region of interest.)
  //  H_min = H of the nodes alternating between a quarter and three quarters of the depth, the
  //         evenly spread zigzag (0 if that is not below H_max).
  //  P_min = the waypoints on a straight line; P_max = the waypoints zigzagging between the
  //         surface and the bottom (§4.4.7: the longest path).
  const double depth = objective.column().depth_m;
  auto with_depths = [&](auto depth_of) {
    std::vector<Point> nodes = layout.nodes();
    for (size_t i = 0; i < nodes.size(); ++i) nodes[i].z_m = depth_of(i);
    return nodes;
  };
  std::vector<Point> xs_sorted = layout.nodes();
  std::vector<size_t> order(xs_sorted.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return xs_sorted[a].x_m < xs_sorted[b].x_m; });
  std::vector<size_t> rank(order.size());
  for (size_t r = 0; r < order.size(); ++r) rank[order[r]] = r;

  // The references use the base water's σs, σd only: a region of interest with a small σd makes
  // H of a far layout astronomically large (e^28 for σd = 2 m across 15 m), which would freeze
  // every node; its own weight in the gradient still draws the nodes in.
  const CovarianceModel& cov = objective.covariance();
  const SensingObjective base(objective.column(), CovarianceModel(cov.scales(0), {}, cov.amplitude()));
  Normalization n;
  n.h_max = base.value(with_depths([&](size_t) { return 0.5 * depth; }));
  n.h_min = base.value(with_depths([&](size_t i) { return rank[i] % 2 ? 0.75 * depth : 0.25 * depth; }));
  if (!(n.h_max > n.h_min)) n.h_min = 0.0;
  if (!(n.h_max > n.h_min)) n.h_max = n.h_min + 1.0;  // no nodes: any positive range
  std::vector<Point> straight = layout.waypoints;
  std::vector<Point> zigzag = layout.waypoints;
  for (size_t i = 0; i < straight.size(); ++i) {
    straight[i].z_m = 0.5 * depth;
    zigzag[i].z_m = i % 2 ? depth : 0.0;
  }
  n.p_min = path_cost(straight);
  n.p_max = path_cost(zigzag);
  return n;
}

double combined_objective(const SensingObjective& objective, const Normalization& norm, double alpha,
                          const Layout& layout, double* sensing, double* path_m) {
  const double h = objective.value(layout.nodes());
  const double p = path_cost(layout.waypoints);
  if (sensing) *sensing = h;
  if (path_m) *path_m = p;
  const double h_bar = (h - norm.h_min) * norm.h_scale();                               // eq. 4.20
  const double p_bar = norm.p_scale() > 0.0 ? (p - norm.p_min) * norm.p_scale() : 0.0;  // eq. 4.21
  return (1.0 - alpha) * h_bar + alpha * p_bar;                                         // eq. 4.23
}

double combined_gradient_z(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                           const std::vector<Point>& known, size_t self, double x_lo_m, double x_hi_m, bool is_waypoint,
                           const std::vector<Point>& chain) {
  const double dh = objective.gradient_z(known, self, x_lo_m, x_hi_m) * norm.h_scale();  // eq. 4.24
  double dp = 0.0;
  if (is_waypoint && params.alpha > 0.0) {
    dp = path_cost_gradient_z(known[self], chain) * norm.p_scale();  // eq. 4.12, 4.25
  }
  return (1.0 - params.alpha) * dh + params.alpha * dp;  // eq. 4.26
}

double depth_step(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                  const std::vector<Point>& known, size_t self, double x_lo_m, double x_hi_m, bool is_waypoint,
                  const std::vector<Point>& chain) {
  const double grad = combined_gradient_z(objective, params, norm, known, self, x_lo_m, x_hi_m, is_waypoint, chain);
  const double step = -params.k * grad;  // eq. 3.9
  // NaN cannot reach here (the gradient is finite by construction); clamp bounds the rest.
  return std::clamp(step, -params.max_step_m, params.max_step_m);
}

double local_objective(const SensingObjective& objective, const AdaptiveParams& params, const Normalization& norm,
                       const std::vector<Point>& known, double slab_lo_m, double slab_hi_m,
                       const std::vector<std::pair<Point, Point>>& pairs) {
  double p = 0.0;
  for (const auto& [a, b] : pairs) p += distance_m(a, b);
  return (1.0 - params.alpha) * objective.value_in(known, slab_lo_m, slab_hi_m) * norm.h_scale() +
         params.alpha * p * norm.p_scale();
}

double finish_objective(float partial, const AdaptiveParams& params, const Normalization& norm) {
  return static_cast<double>(partial) - (1.0 - params.alpha) * norm.h_min * norm.h_scale() -
         params.alpha * norm.p_min * norm.p_scale();
}

std::optional<FieldError> validate(const AdaptiveParams& p) {
  namespace lim = adaptive_limits;
  for (auto error :
       {check_field("alpha", p.alpha, lim::kAlpha), check_field("k", p.k, lim::kK),
        check_field("hops", p.hops, lim::kHops), check_field("max_step_m", p.max_step_m, lim::kMaxStep_m),
        check_field("min_iterations", p.min_iterations, lim::kMinIterations),
        check_field("patience", p.patience, lim::kPatience), check_field("tolerance", p.tolerance, lim::kTolerance),
        check_field("max_iterations", p.max_iterations, lim::kMaxIterations),
        check_field("heartbeat_rounds", p.heartbeat_rounds, lim::kHeartbeatRounds),
        check_field("lost_after_heartbeats", p.lost_after_heartbeats, lim::kLostAfterHeartbeats),
        check_field("slot_guard_s", p.slot_guard_s, lim::kSlotGuard_s)}) {
    if (error) return error;
  }
  return std::nullopt;
}

namespace {

const AdaptiveParams& checked(const AdaptiveParams& params) {
  if (auto bad = validate(params)) throw std::invalid_argument(describe(*bad, "adaptive"));
  return params;
}

}  // namespace

AdaptiveController::AdaptiveController(const SensingObjective& objective, const Layout& initial,
                                       const AdaptiveParams& params, const Normalization& norm)
    : objective_(objective),
      params_(checked(params)),
      norm_(norm),
      layout_(initial),
      hoods_(make_neighbourhoods(initial, params.hops, objective.column().x_min_m, objective.column().x_max_m)),
      shares_(make_shares(initial, objective.column().x_min_m, objective.column().x_max_m)) {
  for (size_t k = 0; k < layout_.node_count(); ++k) {
    layout_.node(k).z_m = quantize_depth(objective.column().clamp_depth(layout_.node(k).z_m));
  }
  initial_ = layout_;
}

double AdaptiveController::move(size_t k) {
  // Sequential: each node sees the moves made before it; synchronous: the previous state.
  const Layout& view = params_.schedule == Schedule::kSequential ? layout_ : before_;
  const Neighbourhood& nb = hoods_[k];
  known_.clear();
  for (size_t j : nb.known) known_.push_back(view.node(j));
  chain_.clear();
  for (size_t w : nb.chain_prev_next) chain_.push_back(view.waypoints[w]);
  const double step = depth_step(objective_, params_, norm_, known_, nb.self_position, nb.x_lo_m, nb.x_hi_m,
                                 !layout_.is_sensor(k), chain_);
  const double z_old = layout_.node(k).z_m;
  // changeDepth: a hard limit at the column, and the wire's 1 cm resolution.
  layout_.node(k).z_m = quantize_depth(objective_.column().clamp_depth(view.node(k).z_m + step));
  return std::abs(layout_.node(k).z_m - z_old);
}

double AdaptiveController::share_term(size_t s) {
  // What sensor s knows now (its neighbours' latest broadcasts), as the network computes it.
  known_.clear();
  for (size_t j : hoods_[s].known) known_.push_back(layout_.node(j));
  std::vector<std::pair<Point, Point>> pairs;
  for (size_t w : shares_[s].owned) {
    if (w + 1 < layout_.waypoints.size()) pairs.emplace_back(layout_.waypoints[w], layout_.waypoints[w + 1]);
  }
  return local_objective(objective_, params_, norm_, known_, shares_[s].slab_lo_m, shares_[s].slab_hi_m, pairs);
}

void AdaptiveController::relink(std::vector<Neighbourhood> hoods, std::vector<SensorShare> shares,
                                std::vector<bool> lost) {
  hoods_ = std::move(hoods);
  shares_ = std::move(shares);
  lost_ = std::move(lost);
  norm_ = make_normalization(objective_, without_lost(initial_, lost_));
}

void AdaptiveController::restart_from_plan() {
  const size_t n = layout_.sensors.size();
  for (size_t s = 0; s < n; ++s) {
    if (s < lost_.size() && lost_[s]) continue;
    layout_.sensors[s].z_m = initial_.sensors[s].z_m;
    for (size_t w : shares_[s].owned) layout_.waypoints[w].z_m = initial_.waypoints[w].z_m;
  }
}

AdaptiveController::Step AdaptiveController::iterate() {
  if (params_.schedule == Schedule::kSynchronous) before_ = layout_;
  Step step;
  const size_t n = layout_.sensors.size();
  const auto gone = [&](size_t s) { return s < lost_.size() && lost_[s]; };
  for (size_t k = 0; k < n; ++k) {
    if (!gone(k)) step.largest_move_m = std::max(step.largest_move_m, move(k));
  }
  // The token sweeps back: the last sensor's waypoints first (see the header).
  float partial = 0.0f;
  for (size_t s = n; s-- > 0;) {
    if (gone(s)) continue;
    const auto& owned = shares_[s].owned;
    for (auto w = owned.rbegin(); w != owned.rend(); ++w)
      step.largest_move_m = std::max(step.largest_move_m, move(n + *w));
    partial = accumulate_objective(partial, share_term(s));
  }
  step.sweep_objective = finish_objective(partial, params_, norm_);
  return step;
}

Layout without_lost(const Layout& layout, const std::vector<bool>& lost) {
  Layout live;
  live.waypoints = layout.waypoints;
  for (size_t s = 0; s < layout.sensors.size(); ++s) {
    if (s < lost.size() && lost[s]) continue;
    live.sensors.push_back(layout.sensors[s]);
    if (s < layout.sensor_ids.size()) live.sensor_ids.push_back(layout.sensor_ids[s]);
  }
  return live;
}

AdaptiveResult run_adaptive(const SensingObjective& objective, const Layout& initial, const AdaptiveParams& params,
                            const Normalization& norm, const std::function<void(const IterationRecord&)>& progress,
                            bool record_posterior, const std::vector<ChainRelink>& relinks) {
  if (params.schedule == Schedule::kParallel)
    return run_parallel(objective, initial, params, norm, progress, record_posterior);
  std::optional<PosteriorError> posterior;
  if (record_posterior) posterior.emplace(objective.column(), objective.covariance());
  AdaptiveController controller(objective, initial, params, norm);

  AdaptiveResult result;
  result.initial = initial;
  result.normalization = norm;
  auto record = [&](int iteration, double largest) {
    IterationRecord r;
    r.iteration = iteration;
    // A lost sensor senses nothing (the network's report leaves it out the same way).
    const Layout live = controller.lost().empty() ? Layout{} : without_lost(controller.layout(), controller.lost());
    const Layout& layout = controller.lost().empty() ? controller.layout() : live;
    // The recorded objective keeps the deployment's normalization, as the network's report does
    // (the controller steps with the live layout's after a loss).
    r.objective = combined_objective(objective, norm, params.alpha, layout, &r.sensing, &r.path_cost_m);
    r.largest_move_m = largest;
    if (posterior) r.posterior = posterior->mean(layout.nodes());
    result.history.push_back(r);
    if (progress) progress(r);
    return r.objective;
  };
  // The rule reads the sweep objective, the one a network can sum along its token.
  ConvergenceRule rule(params);
  int rule_from = 0;  // iterations before the rule's re-opening (a relink)
  auto relink = relinks.begin();
  record(0, 0.0);
  for (int it = 1; it <= params.max_iterations; ++it) {
    bool judged = true;
    for (; relink != relinks.end() && relink->at_iteration <= it; ++relink) {
      // The token chain found the loss in this sweep: the test starts afresh under the new chain
      // with the next sweep, as the first sensor's does (SensorAgent::close_sweep).
      controller.relink(relink->hoods, relink->shares, relink->lost);
      rule = ConvergenceRule(params);
      rule_from = it;
      judged = false;
    }
    const AdaptiveController::Step step = controller.iterate();
    record(it, step.largest_move_m);
    result.iterations = it;
    if (judged && rule.update(it - rule_from, step.sweep_objective)) {
      result.converged = true;
      break;
    }
    if (!judged) controller.restart_from_plan();  // the next sweep adapts from the plan
  }
  result.final = controller.layout();
  result.lost = controller.lost();
  return result;
}

}  // namespace aquapath::core
