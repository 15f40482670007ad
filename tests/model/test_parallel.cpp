// The parallel schedule in-process: neighbours never move in the same round, the Final wave runs
// out from the shore, local termination stops every sensor, and the result is as good as the
// sequential sweep's.

#include <gtest/gtest.h>

#include <algorithm>

#include "core/model/parallel.h"
#include "core/model/posterior.h"
#include "test_support.h"

namespace aquapath::core {
namespace {

using test::straight_layout;
using test::thesis_column;

AdaptiveParams parallel_params(double alpha) {
  AdaptiveParams p;
  p.alpha = alpha;
  p.schedule = Schedule::kParallel;
  return p;
}

struct Outcome {
  AdaptiveResult result;
  ParallelRounds rounds;
};

Outcome run(const Layout& initial, const AdaptiveParams& params, int n) {
  const WaterColumn column = thesis_column(n);
  const SensingObjective obj(column, CovarianceModel(Sigmas{5, 4}, {}));
  Outcome r;
  r.result = run_parallel(obj, initial, params, make_normalization(obj, initial), {}, true, &r.rounds);
  return r;
}

TEST(Parallel, EverySensorBecomesFinalInARoundOfItsColour) {
  const Layout initial = straight_layout(10, 3);
  const Outcome r = run(initial, parallel_params(0.1), 10);
  ASSERT_EQ(r.rounds.sensor_rounds.size(), 10u);
  EXPECT_TRUE(r.result.converged);
  EXPECT_EQ(r.result.iterations, r.rounds.rounds);
  EXPECT_EQ(static_cast<int>(r.result.history.size()), r.rounds.rounds + 1);
  for (size_t s = 0; s < 10; ++s) {
    EXPECT_GT(r.rounds.sensor_rounds[s], 0) << s;
    // In a round of its own colour (rounds count from 1: round r has colour (r - 1) mod 2).
    EXPECT_EQ((r.rounds.sensor_rounds[s] - 1) % 2, static_cast<int>(s % 2)) << s;
  }
  EXPECT_EQ(r.rounds.rounds, *std::max_element(r.rounds.sensor_rounds.begin(), r.rounds.sensor_rounds.end()));
}

TEST(Parallel, NeighboursNeverMoveInTheSameRound) {
  // Drive ten ParallelSensors by hand as run_parallel does and check, round by round, that only
  // the nodes of sensors of the round's colour changed.
  const int n = 10;
  const WaterColumn column = thesis_column(n);
  const SensingObjective obj(column, CovarianceModel(Sigmas{5, 4}, {}));
  const Layout initial = straight_layout(n, 3);
  const AdaptiveParams params = parallel_params(0.1);
  const Normalization norm = make_normalization(obj, initial);
  const auto hoods = make_neighbourhoods(initial, params.hops, column.x_min_m, column.x_max_m);
  const auto shares = make_shares(initial, column.x_min_m, column.x_max_m);
  std::vector<ParallelSensor> sensors;
  for (size_t s = 0; s < static_cast<size_t>(n); ++s)
    sensors.emplace_back(obj, params, norm, initial, hoods, shares, s);
  int moved_rounds = 0;
  for (int round = 0; round < 400; ++round) {
    const size_t colour = static_cast<size_t>(round % 2);
    std::vector<std::vector<double>> before(static_cast<size_t>(n));
    for (size_t s = 0; s < static_cast<size_t>(n); ++s) {
      for (size_t k : sensors[s].own_nodes()) before[s].push_back(sensors[s].depth(k));
    }
    for (size_t s = colour; s < static_cast<size_t>(n); s += 2) sensors[s].take_turn();
    bool any = false;
    for (size_t s = 0; s < static_cast<size_t>(n); ++s) {
      const auto& own = sensors[s].own_nodes();
      for (size_t i = 0; i < own.size(); ++i) {
        const bool changed = sensors[s].depth(own[i]) != before[s][i];
        if (s % 2 != colour) {
          EXPECT_FALSE(changed) << "round " << round << " sensor " << s;
        }
        any = any || changed;
      }
    }
    moved_rounds += any;
    for (size_t s = colour; s < static_cast<size_t>(n); s += 2) {
      for (size_t t = 0; t < static_cast<size_t>(n); ++t) {
        if (t == s) continue;
        for (size_t k : sensors[s].own_nodes()) sensors[t].learn_depth(k, sensors[s].depth(k));
        sensors[t].learn_state(s, sensors[s].state());
      }
    }
  }
  EXPECT_GT(moved_rounds, 20);  // it did move
  for (const auto& s : sensors) EXPECT_EQ(s.state(), QuietState::kFinal);
}

TEST(Parallel, AFinalSensorIgnoresItsOwnNodesNewsAndNeverMovesAgain) {
  const WaterColumn column = thesis_column(2);
  const SensingObjective obj(column, CovarianceModel(Sigmas{5, 4}, {}));
  const Layout initial = straight_layout(2, 1);
  const AdaptiveParams params = parallel_params(0.1);
  const Normalization norm = make_normalization(obj, initial);
  const auto hoods = make_neighbourhoods(initial, 1, column.x_min_m, column.x_max_m);
  const auto shares = make_shares(initial, column.x_min_m, column.x_max_m);
  ParallelSensor a(obj, params, norm, initial, hoods, shares, 0);
  const double own = a.depth(0);
  a.learn_depth(0, own + 5.0);  // news of its own node from elsewhere: not taken
  EXPECT_EQ(a.depth(0), own);
  a.learn_state(0, QuietState::kFinal);  // nor its own state
  EXPECT_EQ(a.state(), QuietState::kActive);
  for (int i = 0; i < 1000 && a.state() != QuietState::kFinal; ++i) {
    a.take_turn();
    a.learn_state(1, QuietState::kQuiet);
  }
  ASSERT_EQ(a.state(), QuietState::kFinal);
  const double settled = a.depth(0);
  const int turns = a.turns();
  a.learn_depth(1, 29.0);  // a neighbour moves far away
  a.learn_state(1, QuietState::kActive);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.take_turn().largest_move_m, 0.0);
  EXPECT_EQ(a.depth(0), settled);
  EXPECT_EQ(a.turns(), turns);
}

TEST(Parallel, QualityMatchesTheSequentialSweep) {
  // The default network (10 sensors, V = 3, α 0.1): the posterior error within 0.005 of the
  // sequential sweep's (measured: parallel 0.6729, sequential 0.6761).
  const int n = 10;
  const WaterColumn column = thesis_column(n);
  const SensingObjective obj(column, CovarianceModel(Sigmas{5, 4}, {}));
  const Layout initial = straight_layout(n, 3);
  const Normalization norm = make_normalization(obj, initial);
  AdaptiveParams seq;
  seq.alpha = 0.1;
  const AdaptiveResult s = run_adaptive(obj, initial, seq, norm, {}, true);
  const AdaptiveResult p = run_adaptive(obj, initial, parallel_params(0.1), norm, {}, true);  // dispatches
  EXPECT_TRUE(p.converged);
  EXPECT_LT(p.history.back().posterior, p.history.front().posterior);
  EXPECT_NEAR(p.history.back().posterior, s.history.back().posterior, 0.005);
}

TEST(Parallel, MaxIterationsStopsAnUnconvergedNetwork) {
  AdaptiveParams params = parallel_params(0.1);
  params.min_iterations = 0;
  params.max_iterations = 3;
  params.tolerance = 0.0;
  params.patience = 1000;
  const Outcome r = run(straight_layout(6, 3), params, 6);
  EXPECT_FALSE(r.result.converged);
  for (int round : r.rounds.sensor_rounds) EXPECT_GT(round, 0);
  EXPECT_LE(r.rounds.rounds, 2 * params.max_iterations + 4);
}

}  // namespace
}  // namespace aquapath::core
