#include "core/model/parallel.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/geometry/quanta.h"
#include "core/model/posterior.h"

namespace aquapath::core {

ParallelSensor::ParallelSensor(const SensingObjective& objective, const AdaptiveParams& params,
                               const Normalization& norm, const Layout& initial,
                               const std::vector<Neighbourhood>& hoods, const std::vector<SensorShare>& shares,
                               size_t index)
    : objective_(objective),
      params_(params),
      norm_(norm),
      initial_(initial),
      hoods_(&hoods),
      shares_(&shares),
      index_(index),
      rule_(params) {
  own_.push_back(index);
  for (size_t w : shares[index].owned) own_.push_back(initial.sensors.size() + w);
  cap_.assign(own_.size(), params.max_step_m);
  last_step_.assign(own_.size(), 0.0);
  depth_.resize(initial.node_count());
  for (size_t k = 0; k < depth_.size(); ++k) depth_[k] = initial.node(k).z_m;
  states_.assign(initial.sensors.size(), QuietState::kActive);
  lost_.assign(initial.sensors.size(), false);
}

void ParallelSensor::relink(const std::vector<Neighbourhood>& hoods, const std::vector<SensorShare>& shares,
                            const std::vector<bool>& lost) {
  const auto prev = live_prev(), next = live_next();
  hoods_ = &hoods;
  shares_ = &shares;
  lost_.assign(states_.size(), false);
  for (size_t s = 0; s < lost.size() && s < lost_.size(); ++s) lost_[s] = lost[s] && s != index_;
  if (live_prev() == prev && live_next() == next) return;
  // Its chain neighbours changed (it is a neighbour of a sensor lost or back). It moves the
  // waypoints it owns now (adopted ones too: from the depth it knows; it does not send them, its
  // slot holds its deployment's entries) and adapts again under the re-linked chain, whatever its
  // state (Final too), with its rule and step caps afresh: the rule's best and the halved caps
  // belong to the old chain. min_iterations counts from here; max_iterations stays its total turns.
  own_.assign(1, index_);
  for (size_t w : shares[index_].owned) own_.push_back(initial_.sensors.size() + w);
  cap_.assign(own_.size(), params_.max_step_m);
  last_step_.assign(own_.size(), 0.0);
  if (turns_ < params_.max_iterations) reopen();
}

void ParallelSensor::reopen() {
  cap_.assign(own_.size(), params_.max_step_m);
  last_step_.assign(own_.size(), 0.0);
  state_ = QuietState::kActive;
  rule_ = ConvergenceRule(params_);
  rule_from_ = turns_;
  converged_ = false;
  ++reopened_;
}

void ParallelSensor::restart_from_plan() {
  // One without the turns left to converge again (min_iterations and patience) keeps the layout it
  // has: a restart then would end it near the plan, unconverged. relink() has re-opened it.
  if (static_cast<long long>(turns_) + params_.min_iterations + params_.patience >
      static_cast<long long>(params_.max_iterations)) {
    return;
  }
  for (size_t i = 0; i < (frozen_ ? 1 : own_.size()); ++i) depth_[own_[i]] = initial_.node(own_[i]).z_m;
  reopen();
}

void ParallelSensor::freeze_waypoints() { frozen_ = true; }

std::optional<size_t> ParallelSensor::live_prev() const {
  for (size_t t = index_; t-- > 0;) {
    if (!lost_[t]) return t;
  }
  return std::nullopt;
}

std::optional<size_t> ParallelSensor::live_next() const {
  for (size_t t = index_ + 1; t < lost_.size(); ++t) {
    if (!lost_[t]) return t;
  }
  return std::nullopt;
}

void ParallelSensor::learn_depth(size_t k, double z_m) {
  if (k < depth_.size() && std::find(own_.begin(), own_.end(), k) == own_.end()) depth_[k] = z_m;
}

void ParallelSensor::learn_state(size_t s, QuietState state) {
  if (s < states_.size() && s != index_) states_[s] = state;
}

double ParallelSensor::move(size_t k) {
  // UPDATEDEPTH for node k from the table: its own nodes as they are now, the others as heard.
  const size_t n = initial_.sensors.size();
  const Neighbourhood& nb = (*hoods_)[k];
  std::vector<Point> known, chain;
  known.reserve(nb.known.size());
  for (size_t j : nb.known) known.push_back({initial_.node(j).x_m, depth_[j]});
  for (size_t w : nb.chain_prev_next) chain.push_back({initial_.waypoints[w].x_m, depth_[n + w]});
  // Eq. 3.9 with a step cap of its own per node: halved when the step turns round, grown by a
  // fifth (up to max_step_m) when it keeps its direction. Capped steps of the thesis' gain
  // otherwise circle the optimum for ever, which a sensor's own rule cannot tell from progress
  // once its neighbours circle too (the sequential sweep's global rule calls that quiet).
  const double raw = -params_.k * combined_gradient_z(objective_, params_, norm_, known, nb.self_position, nb.x_lo_m,
                                                      nb.x_hi_m, k >= n, chain);
  const size_t slot = static_cast<size_t>(std::find(own_.begin(), own_.end(), k) - own_.begin());
  double& cap = cap_[slot];
  double& last = last_step_[slot];
  if (raw * last < 0.0) {
    cap *= 0.5;
  } else if (raw * last > 0.0) {
    cap = std::min(params_.max_step_m, cap * 1.2);
  }
  const double step = std::clamp(raw, -cap, cap);
  if (step != 0.0) last = step;
  const double z_old = depth_[k];
  depth_[k] = quantize_depth(objective_.column().clamp_depth(z_old + step));
  return std::abs(depth_[k] - z_old);
}

double ParallelSensor::term() const {
  // Its term of the objective: the sensing over its slab and the chain segments from its
  // waypoints, with what it knows (as the sequential sweep sums them).
  const size_t n = initial_.sensors.size();
  std::vector<Point> known;
  for (size_t j : (*hoods_)[index_].known) known.push_back({initial_.node(j).x_m, depth_[j]});
  std::vector<std::pair<Point, Point>> pairs;
  for (size_t w : (*shares_)[index_].owned) {
    if (w + 1 < initial_.waypoints.size()) {
      pairs.emplace_back(Point{initial_.waypoints[w].x_m, depth_[n + w]},
                         Point{initial_.waypoints[w + 1].x_m, depth_[n + w + 1]});
    }
  }
  const SensorShare& share = (*shares_)[index_];
  return local_objective(objective_, params_, norm_, known, share.slab_lo_m, share.slab_hi_m, pairs);
}

ParallelSensor::Turn ParallelSensor::take_turn() {
  Turn turn;
  if (state_ == QuietState::kFinal) return turn;
  const QuietState before = state_;
  ++turns_;
  if (state_ == QuietState::kQuiet) {
    if (turns_ <= params_.max_iterations && std::abs(term() - quiet_term_) > params_.tolerance) {
      state_ = QuietState::kActive;  // a neighbour's news changed its term: work again
      rule_ = ConvergenceRule(params_);
    } else {
      const auto prev = live_prev(), next = live_next();
      const bool prev_quiet = !prev || states_[*prev] != QuietState::kActive;
      const bool next_quiet = !next || states_[*next] != QuietState::kActive;
      if (prev_quiet && next_quiet) {
        state_ = QuietState::kFinal;
        final_turn_ = turns_;
      }
      turn.state_changed = state_ != before;
      return turn;
    }
  }
  // Frozen (its waypoints handed to the robot): itself only, own_'s first.
  for (size_t i = 0; i < (frozen_ ? 1 : own_.size()); ++i)
    turn.largest_move_m = std::max(turn.largest_move_m, move(own_[i]));
  const double j = term();
  terms_.push_back(j);
  const bool converged = rule_.update(turns_ - rule_from_, j);
  if (converged || turns_ >= params_.max_iterations) {
    state_ = QuietState::kQuiet;
    converged_ = converged;
    quiet_term_ = j;
  }
  turn.state_changed = state_ != before;
  return turn;
}

AdaptiveResult run_parallel(const SensingObjective& objective, const Layout& initial, const AdaptiveParams& params,
                            const Normalization& norm, const std::function<void(const IterationRecord&)>& progress,
                            bool record_posterior, ParallelRounds* rounds) {
  if (auto bad = validate(params)) throw std::invalid_argument(describe(*bad, "adaptive"));
  const WaterColumn& column = objective.column();
  Layout layout = initial;
  for (size_t k = 0; k < layout.node_count(); ++k) {
    layout.node(k).z_m = quantize_depth(column.clamp_depth(layout.node(k).z_m));
  }
  const std::vector<Neighbourhood> hoods = make_neighbourhoods(layout, params.hops, column.x_min_m, column.x_max_m);
  const std::vector<SensorShare> shares = make_shares(layout, column.x_min_m, column.x_max_m);
  const Layout plan = layout;  // the sensors' references: x and the initial depths
  const size_t n = layout.sensors.size();
  std::vector<ParallelSensor> sensors;
  sensors.reserve(n);
  for (size_t s = 0; s < n; ++s) sensors.emplace_back(objective, params, norm, plan, hoods, shares, s);

  std::optional<PosteriorError> posterior;
  if (record_posterior) posterior.emplace(column, objective.covariance());
  AdaptiveResult result;
  result.initial = initial;
  result.normalization = norm;
  auto record = [&](int round, double largest) {
    IterationRecord r;
    r.iteration = round;
    r.objective = combined_objective(objective, norm, params.alpha, layout, &r.sensing, &r.path_cost_m);
    r.largest_move_m = largest;
    if (posterior) r.posterior = posterior->mean(layout.nodes());
    result.history.push_back(r);
    if (progress) progress(r);
  };
  record(0, 0.0);
  ParallelRounds out;
  out.sensor_rounds.assign(n, 0);
  const int cap = 2 * params.max_iterations + 4;
  const auto reach = static_cast<size_t>(std::max(1, params.hops));  // who uses a sensor's news
  int round = 0;
  while (n > 0 && round < cap) {
    const int colour = round % 2;
    double largest = 0.0;
    for (size_t s = static_cast<size_t>(colour); s < n; s += 2) {
      largest = std::max(largest, sensors[s].take_turn().largest_move_m);
      if (sensors[s].state() == QuietState::kFinal && out.sensor_rounds[s] == 0) out.sensor_rounds[s] = round + 1;
    }
    // The round's end: everyone in reach hears the movers' depths and states.
    for (size_t s = static_cast<size_t>(colour); s < n; s += 2) {
      const ParallelSensor& mover = sensors[s];
      for (size_t t = s >= reach ? s - reach : 0; t <= std::min(n - 1, s + reach); ++t) {
        if (t == s) continue;
        for (size_t k : mover.own_nodes()) sensors[t].learn_depth(k, mover.depth(k));
        sensors[t].learn_state(s, mover.state());
      }
      for (size_t k : mover.own_nodes()) layout.node(k).z_m = mover.depth(k);
    }
    ++round;
    record(round, largest);
    if (std::all_of(sensors.begin(), sensors.end(), [](const auto& p) { return p.state() == QuietState::kFinal; }))
      break;
  }
  out.rounds = round;
  result.iterations = round;
  result.converged = true;
  for (const ParallelSensor& p : sensors) {
    result.converged = result.converged && p.converged() && p.state() == QuietState::kFinal;
  }
  result.final = layout;
  if (rounds) *rounds = std::move(out);
  return result;
}

}  // namespace aquapath::core
