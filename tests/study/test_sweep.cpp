#include <gtest/gtest.h>

#include <algorithm>

#include "core/study/sweep.h"
#include "idl/wire.h"

namespace aquapath::core {
namespace {

/// Expects `f` to throw a ScenarioError whose message holds every one of `parts`.
template <class F>
void expect_error(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(Vary, RangesListsAndChoices) {
  const VaryAxis range = parse_vary("adaptive.alpha=0:0.3:0.1");
  EXPECT_EQ(range.key, "adaptive.alpha");
  EXPECT_EQ(range.values, (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));  // not 0.30000000000000004
  EXPECT_EQ(parse_vary("robot_waypoints.per_gap=1,2,3").values, (std::vector<std::string>{"1", "2", "3"}));
  // Every schedule of the key table: a schedule added to the table is swept without another line.
  const VaryAxis all = parse_vary("adaptive.schedule=*");
  const ScenarioKey* key = find_scenario_key("adaptive.schedule");
  ASSERT_NE(key, nullptr);
  EXPECT_EQ(all.values, key->choices);
  EXPECT_GE(all.values.size(), 2u);
  EXPECT_EQ(parse_vary("adaptive.alpha=0:1:0.01").values.size(), 101u);
}

TEST(Vary, BadExpressionsNameTheKey) {
  expect_error([] { parse_vary("adaptive.alfa=0.1"); }, {"--vary adaptive.alfa", "not a scenario key"});
  expect_error([] { parse_vary("adaptive.alpha=0:2:0.5"); }, {"adaptive.alpha", "'1.5'", "out of range", "[0, 1]"});
  expect_error([] { parse_vary("adaptive.k=1,x"); }, {"adaptive.k", "'x'", "not a number"});
  expect_error([] { parse_vary("adaptive.hops=1.5"); }, {"adaptive.hops", "whole number"});
  expect_error([] { parse_vary("adaptive.schedule=fast"); }, {"adaptive.schedule", "'fast'", "sequential"});
  expect_error([] { parse_vary("adaptive.alpha=0.5:0.1:0.1"); }, {"adaptive.alpha", "TO must be >= FROM"});
  expect_error([] { parse_vary("adaptive.alpha=0:1:0"); }, {"adaptive.alpha", "STEP must be > 0"});
  expect_error([] { parse_vary("adaptive.alpha=0:1"); }, {"adaptive.alpha", "FROM:TO:STEP"});
  expect_error([] { parse_vary("sensors.depths_m=1,2"); }, {"sensors.depths_m", "list key"});
  expect_error([] { parse_vary("adaptive.alpha"); }, {"--vary", "KEY="});
  expect_error([] { parse_vary("adaptive.alpha="); }, {"adaptive.alpha", "no values"});
  expect_error([] { parse_vary("adaptive.alpha=0.1,,0.2"); }, {"adaptive.alpha", "empty value"});
}

const char* kSmall =
    "water_column: {depth_m: 30, grid_m: 2}\n"
    "sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10]}\n"
    "robot_waypoints: {per_gap: 1, depths_m: 10}\n"
    "algorithm: all\n"
    "adaptive: {min_iterations: 5, max_iterations: 40}\n"
    "comparison: {per_gap: [1, 2]}\n";

SweepSpec small_spec(int jobs) {
  SweepSpec spec;
  spec.scenario_path = "small.yaml";
  spec.scenario_text = kSmall;
  spec.layouts = 6;
  spec.seed = 7;
  spec.jobs = jobs;
  spec.vary = {parse_vary("adaptive.alpha=0.1,0.5")};
  return spec;
}

// The same seed gives the same results, to the byte, whatever the number of threads.
TEST(Sweep, DeterministicAcrossJobs) {
  const std::string one = sweep_json(run_sweep(small_spec(1))).dump();
  const std::string three = sweep_json(run_sweep(small_spec(3))).dump();
  EXPECT_EQ(one, three);
  SweepSpec other = small_spec(1);
  other.seed = 8;
  EXPECT_NE(sweep_json(run_sweep(other)).dump(), one);  // another seed, other layouts
}

TEST(Sweep, PairedRunsWinsAndRandomLayouts) {
  const SweepResult r = run_sweep(small_spec(2));
  ASSERT_EQ(r.points.size(), 2u);
  const SweepPoint& p = r.points.front();
  // depth, then voronoi, tanbug, adaptive for V = 1 and V = 2.
  ASSERT_EQ(p.runs.size(), 7u);
  EXPECT_EQ(p.runs[0].label, "depth");
  EXPECT_EQ(p.runs[1].label, "voronoi V=1");
  EXPECT_EQ(p.runs[6].label, "adaptive V=2");
  // Each layout and group has one winner or a tie: 6 layouts x 2 groups.
  int wins = p.ties_posterior;
  for (const SweepRun& run : p.runs) wins += run.wins_posterior;
  EXPECT_EQ(wins, 12);
  // The layouts differ (random depths): Algorithm 1's final posterior is not constant.
  const auto& depth = p.runs[0].values[metric_index("posterior_final")];
  EXPECT_GT(*std::max_element(depth.begin(), depth.end()) - *std::min_element(depth.begin(), depth.end()), 1e-3);
  // The same layouts at both points (paired across the grid): Algorithm 1 ignores α.
  EXPECT_EQ(r.points[1].runs[0].values[metric_index("posterior_final")], depth);
  // Summary n counts the layouts.
  EXPECT_EQ(p.runs[1].summaries[metric_index("posterior_final")].n, 6);
}

TEST(Sweep, RefusedGridPointNamesTheKey) {
  SweepSpec spec = small_spec(1);
  spec.vary = {parse_vary("water_column.depth_m=5")};  // the sensors at 10 m no longer fit
  expect_error([&] { run_sweep(spec); }, {"--vary water_column.depth_m=5", "sensors.depths_m[0]"});
  spec.vary = {};
  spec.layouts = 0;
  expect_error([&] { run_sweep(spec); }, {"--layouts"});
}

// sensors.count resizes the depth list: a network of another size from the same file.
TEST(Sweep, NetworkSizeByCount) {
  SweepSpec spec = small_spec(1);
  spec.algorithm = Algorithm::kAdaptive;
  spec.layouts = 2;
  spec.vary = {parse_vary("sensors.count=2,6")};
  const SweepResult r = run_sweep(spec);
  EXPECT_EQ(r.points[0].scenario.layout.sensors.size(), 2u);
  EXPECT_EQ(r.points[1].scenario.layout.sensors.size(), 6u);
}

// Network mode: bytes and simulated time per run, in the tables, samples and figures; the outputs
// do not depend on the number of threads either (each run has its own simulator and channel seed).
TEST(Sweep, NetworkModeBytesAndTimeAcrossJobs) {
  auto spec = [](int jobs) {
    SweepSpec s = small_spec(jobs);
    s.network = true;
    s.payload_bytes = wire::cdr_size;
    s.algorithm = Algorithm::kAdaptive;
    s.layouts = 3;
    s.vary = {parse_vary("adaptive.schedule=sequential,parallel")};
    return s;
  };
  const SweepResult one = run_sweep(spec(1));
  const SweepResult two = run_sweep(spec(2));
  EXPECT_EQ(sweep_json(one).dump(), sweep_json(two).dump());
  EXPECT_EQ(sweep_markdown(one), sweep_markdown(two));
  ASSERT_EQ(one.points.size(), 2u);
  for (const SweepPoint& p : one.points) {
    ASSERT_EQ(p.runs.size(), 1u);
    for (const char* m : {"bytes_sent", "sim_time_s", "sim_time_converged_s"}) {
      const Summary& s = p.runs[0].summaries[metric_index(m)];
      EXPECT_EQ(s.n, 3) << m;
      EXPECT_GT(s.min, 0.0) << m;
    }
  }
  const nlohmann::json j = sweep_json(one);
  EXPECT_EQ(j["mode"], "network");
  EXPECT_EQ(j["points"][1]["runs"][0]["samples"]["bytes_sent"].size(), 3u);
  EXPECT_NE(sweep_markdown(one).find("simulated time to converge (s)"), std::string::npos);
  // Named values: one box chart per metric with both schedules side by side.
  bool boxes = false;
  for (const auto& f : sweep_figures(one)) {
    if (f.first == "boxes_bytes_sent.svg") {
      boxes = f.second.find("data-name=\"sequential\"") != std::string::npos &&
              f.second.find("data-name=\"parallel\"") != std::string::npos;
    }
  }
  EXPECT_TRUE(boxes);
  SweepSpec no_sizer = spec(1);
  no_sizer.payload_bytes = nullptr;
  EXPECT_THROW(run_sweep(no_sizer), std::invalid_argument);
}

}  // namespace
}  // namespace aquapath::core
