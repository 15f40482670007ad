// Faults the network survives (docs/faults.md): sensors that crash, fall silent or lose frames in
// a burst, in both modes; a node whose host is gone is the crash entry at that time.

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/model/posterior.h"
#include "core/protocols/agents.h"
#include "core/protocols/parallel_sensor_agent.h"
#include "core/run/network_runner.h"
#include "core/run/runner.h"
#include "idl/wire.h"

namespace aquapath::core {
namespace {

const char* kModem = "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}";

/// The thesis' 10-sensor network of §5.9.5 (V = 3, k = 4000) over the modem, with `faults`.
/// `schedule` names adaptive.schedule ("": the default, sequential).
Scenario network(const std::string& faults, const std::string& extra = "", const std::string& schedule = "") {
  return parse_scenario(std::string(R"(
seed: 1
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 4000, hops: 1, max_iterations: 100)") +
                            (schedule.empty() ? "" : ", schedule: " + schedule) + R"(}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)" + kModem + "\n" + extra + (faults.empty() ? "" : "faults:\n" + faults),
                        "test");
}

std::string json_of(const RunRecord& r) {
  Report rep;
  rep.runs = {r};
  return to_json(rep);
}

TEST(Faults, AdaptiveSurvivesACrashedSensorAndSaysWhen) {
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 4, at_s: 300}"), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.lost_sensors.size(), 1u);
  EXPECT_EQ(r.lost_sensors[0].first, 4);
  EXPECT_EQ(r.lost_sensors[0].second, 300.0);
  EXPECT_NE(r.message.find("sensor 4 at 300 s"), std::string::npos) << r.message;
  // The robot reached the end and sensed past the lost sensor's x (60 m).
  ASSERT_FALSE(r.robot_path.empty());
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
  EXPECT_GT(r.sim_time_s, 300.0);
  // Nine live sensors and the robot: better than the initial layout (all ten at 10 m), and no
  // worse than 0.70 (the fault-free run gives 0.677; the missing-sensor reference 0.6735).
  EXPECT_LT(r.posterior_final, r.posterior_initial);
  EXPECT_LT(r.posterior_final, 0.70);
}

TEST(Faults, DepthControllerReLinksTheChainAroundACrashedSensor) {
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 5, at_s: 50}"), Algorithm::kDepth, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.lost_sensors.size(), 1u);
  EXPECT_EQ(r.lost_sensors[0].first, 5);
  EXPECT_TRUE(r.converged);
  // Sensor 6 moved on after the loss (its neighbourhood now holds sensor 4, not 5).
  const RunRecord clean = run_network_one(network(""), Algorithm::kDepth, {}, wire::cdr_size);
  EXPECT_NE(r.sensors[5].z_m, clean.sensors[5].z_m);
}

TEST(Faults, TheFirstSensorLostAtTheStartIsReplacedByTheNext) {
  // Sensor 1 decides and hands over first: sensor 2 takes over after its watchdog.
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 1, at_s: 0}"), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
  EXPECT_LT(r.posterior_final, r.posterior_initial);
  // The report takes the sweeps, the convergence and its time from sensor 2, which decided (it
  // said 0 iterations, not converged, before). Lost later (300 s), the same.
  for (const int at_s : {0, 300}) {
    const RunRecord q = run_network_one(network("  - {kind: crash, sensor: 1, at_s: " + std::to_string(at_s) + "}"),
                                        Algorithm::kAdaptive, {}, wire::cdr_size);
    EXPECT_GT(q.iterations, 20) << at_s;  // at least min_iterations
    EXPECT_TRUE(q.converged) << at_s;
    EXPECT_GT(q.sim_time_converged_s, static_cast<double>(at_s)) << at_s;
    EXPECT_LT(q.sim_time_converged_s, q.sim_time_end_s) << at_s;
  }
}

TEST(Faults, TwoSensorsLostAtOnceStillComplete) {
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 4, at_s: 300}\n  - {kind: crash, sensor: 9, at_s: 300}"),
                      Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_EQ(r.lost_sensors.size(), 2u);
  EXPECT_LT(r.posterior_final, r.posterior_initial);
}

TEST(Faults, TanBugTakesTheNextSensorFromThePlanWhenTheNamedOneIsGone) {
  // Sensor 3 names sensor 4 as the next; 4 never answers, so the robot heads for sensor 5's
  // planned position and asks it.
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 4, at_s: 0}"), Algorithm::kTanBug, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_NE(r.message.find("robot went on without sensor 4"), std::string::npos) << r.message;
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
}

TEST(Faults, VoronoiConvergecastRelaysPastALostSensor) {
  // Sensor 5's report to sensor 4 goes unanswered: it relays to sensor 3 instead, and the
  // planner plans the path of the nine sensors left.
  const RunRecord r =
      run_network_one(network("  - {kind: crash, sensor: 4, at_s: 0}"), Algorithm::kVoronoi, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
  EXPECT_LT(r.posterior_final, r.posterior_final_without_robot);
}

TEST(Faults, SilentWindowAndLossBurstAreSurvivedAndDeterministic) {
  const std::string faults =
      "  - {kind: silent, sensor: 7, from_s: 100, to_s: 140}\n"
      "  - {kind: loss_burst, from_s: 200, to_s: 260, probability: 0.8}";
  const RunRecord a = run_network_one(network(faults), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord b = run_network_one(network(faults), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord clean = run_network_one(network(""), Algorithm::kAdaptive, {}, wire::cdr_size);
  EXPECT_EQ(a.status, "ok") << a.message;  // a short silence is a few retries, nobody is lost
  EXPECT_TRUE(a.lost_sensors.empty());
  EXPECT_EQ(json_of(a), json_of(b));
  EXPECT_GT(a.ledger.frames_lost, clean.ledger.frames_lost);
}

TEST(Faults, ReferenceCrashAtZeroIsTheMissingSensor) {
  const std::string ref = R"(
seed: 1
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10])";
  const std::string rest = R"(
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 4000, hops: 1, max_iterations: 100}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)";
  const Scenario missing = parse_scenario(ref + ", missing: [4, 9]}" + rest, "missing");
  const Scenario crashed = parse_scenario(
      ref + "}" + rest + "faults:\n  - {kind: crash, sensor: 4, at_s: 0}\n  - {kind: crash, sensor: 9, at_s: 0}",
      "crashed");
  const Report a = run_reference(missing, Algorithm::kAdaptive);
  const Report b = run_reference(crashed, Algorithm::kAdaptive);
  ASSERT_EQ(b.runs.size(), 1u);
  EXPECT_EQ(b.runs[0].status, "degraded");
  EXPECT_EQ(b.runs[0].posterior_final, a.runs[0].posterior_final);
  EXPECT_EQ(b.runs[0].iterations, a.runs[0].iterations);
  ASSERT_EQ(b.runs[0].lost_sensors.size(), 2u);
  EXPECT_EQ(b.runs[0].lost_sensors[1].first, 9);
}

TEST(Faults, ReferenceCrashAtIterationOneIsTheMissingSensor) {
  // It takes part in no iteration: the run is the crash at 0, which is sensors.missing.
  const Report at0 = run_reference(network("  - {kind: crash, sensor: 4, at_s: 0}"), Algorithm::kAdaptive);
  const Report it1 = run_reference(network("  - {kind: crash, sensor: 4, at_iteration: 1}"), Algorithm::kAdaptive);
  ASSERT_EQ(it1.runs.size(), 1u);
  const RunRecord &a = at0.runs[0], &b = it1.runs[0];
  EXPECT_EQ(b.status, "degraded");
  EXPECT_EQ(b.posterior_final, a.posterior_final);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.sensor_ids, a.sensor_ids);  // 4 is not deployed
  EXPECT_EQ(b.sensors, a.sensors);
  EXPECT_EQ(b.sensing_points, a.sensing_points);
  ASSERT_EQ(b.history.size(), a.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(b.history[i].objective, a.history[i].objective) << i;
  const auto j = nlohmann::json::parse(json_of(b))["runs"][0]["lost_sensors"][0];
  EXPECT_EQ(j["id"], 4);
  EXPECT_EQ(j["lost_at_iteration"], 1);
  EXPECT_FALSE(j.contains("lost_at_s"));  // reference mode has no clock
}

TEST(Faults, ReferenceCrashAtALaterIterationReLinksThereAndSaysWhich) {
  const RunRecord clean = run_reference(network(""), Algorithm::kAdaptive).runs[0];
  const RunRecord r =
      run_reference(network("  - {kind: crash, sensor: 4, at_iteration: 6}"), Algorithm::kAdaptive).runs[0];
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_NE(r.message.find("lost sensor 4 at iteration 6"), std::string::npos) << r.message;
  ASSERT_EQ(r.lost_sensors.size(), 1u);
  EXPECT_EQ(r.lost_sensors[0].first, 4);
  EXPECT_EQ(r.lost_at_iteration, std::vector<int>{6});
  const auto j = nlohmann::json::parse(json_of(r))["runs"][0]["lost_sensors"][0];
  EXPECT_EQ(j["lost_at_iteration"], 6);
  EXPECT_FALSE(j.contains("lost_at_s"));
  // Iterations 1-5 are the fault-free run's, to the bit (the history's 0 … 5); from 6 on sensor 4
  // is left out and the chain is re-linked, so the objective differs.
  ASSERT_GT(r.history.size(), 7u);
  for (size_t i = 0; i <= 5; ++i) EXPECT_EQ(r.history[i].objective, clean.history[i].objective) << i;
  EXPECT_NE(r.history[6].objective, clean.history[6].objective);
  // Sensor 4 stays in the record, where it was after iteration 5, and senses nothing: the
  // posterior without the robot is that of the other nine.
  ASSERT_EQ(r.sensor_ids.size(), 10u);
  std::vector<Point> nine;
  for (size_t s = 0; s < r.sensors.size(); ++s) {
    if (r.sensor_ids[s] != 4) nine.push_back(r.sensors[s]);
  }
  const Scenario sc = network("");
  EXPECT_EQ(r.posterior_final_without_robot, PosteriorError(sc.column, sc.covariance).mean(nine));
  EXPECT_NE(r.sensors[3].z_m, clean.sensors[3].z_m);
  // The convergence test re-opened at 6: at least min_iterations (20) counted from there.
  EXPECT_GE(r.iterations, 6 + 20 - 1);
  const Report again = run_reference(network("  - {kind: crash, sensor: 4, at_iteration: 6}"), Algorithm::kAdaptive);
  EXPECT_EQ(json_of(again.runs[0]), json_of(r));  // deterministic
}

TEST(Faults, ACrashAtAnIterationTheRunNeverReachesChangesNothing) {
  // Both modes: the network converges long before iteration 99 (max_iterations 100).
  const RunRecord clean = run_network_one(network(""), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord late = run_network_one(network("  - {kind: crash, sensor: 4, at_iteration: 99}"),
                                         Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_LT(clean.iterations, 99);
  EXPECT_EQ(json_of(late), json_of(clean));
  const RunRecord ref_clean = run_reference(network(""), Algorithm::kAdaptive).runs[0];
  const RunRecord ref_late =
      run_reference(network("  - {kind: crash, sensor: 4, at_iteration: 99}"), Algorithm::kAdaptive).runs[0];
  EXPECT_EQ(json_of(ref_late), json_of(ref_clean));
}

TEST(Faults, NetworkCrashAtAnIterationIsTheSweepsTurnAndMatchesTheReferenceLayout) {
  // Sensor 4 crashes as it would send its DepthUpdate of iteration 6: the token of sweep 6 reached
  // it, sensor 3 gives up on it and re-links, and the run ends degraded naming the iteration.
  const std::string fault = "  - {kind: crash, sensor: 4, at_iteration: 6}";
  const RunRecord r = run_network_one(network(fault), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.lost_sensors.size(), 1u);
  EXPECT_EQ(r.lost_sensors[0].first, 4);
  EXPECT_GT(r.lost_sensors[0].second, 0.0);
  EXPECT_EQ(r.lost_at_iteration, std::vector<int>{6});
  EXPECT_NE(r.message.find("(iteration 6)"), std::string::npos) << r.message;
  const auto j = nlohmann::json::parse(json_of(r))["runs"][0]["lost_sensors"][0];
  EXPECT_EQ(j["lost_at_iteration"], 6);
  EXPECT_EQ(j["lost_at_s"], r.lost_sensors[0].second);
  // The crash happened during sweep 6: after the fault-free run's sweep 5 closed, before its
  // sweep 6 closed (the decider's sweep objectives are the same up to 5).
  const RunRecord clean = run_network_one(network(""), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_GT(r.history.size(), 6u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r.history[i].objective, clean.history[i].objective) << i;
  // The reference run that drops sensor 4 at iteration 6 ends with the same live sensor layout
  // and the same number of iterations: both restart from the plan after sweep 6, with the live
  // layout's normalization and plan at every sensor (the restart's token names sensor 4), so what
  // the network's sensor 3 did in sweep 6 before it found the loss is undone.
  const RunRecord ref = run_reference(network(fault), Algorithm::kAdaptive).runs[0];
  for (size_t s = 0; s < r.sensors.size(); ++s) {
    if (r.sensor_ids[s] == 4) continue;
    EXPECT_EQ(r.sensors[s].z_m, ref.sensors[s].z_m) << "sensor " << s + 1;
  }
  EXPECT_EQ(r.iterations, ref.iterations);
  EXPECT_EQ(r.posterior_final_without_robot, ref.posterior_final_without_robot);
}

TEST(Faults, TheSweepThatFindsALossIsNotJudgedByTheReopenedTest) {
  // Sensor 3 dies at 500 s after its outward turn of sweep 11; sensor 4 adds its term with its
  // old slab before it gives up on 3, so sweep 11's sum lacks sensor 4's share of sensor 3's
  // slab and lies below every later sweep's. Judged, it made each later sweep quiet: the run
  // stopped at min_iterations after the re-opening (30 iterations, posterior 0.6835, above the
  // missing-sensor reference's 0.6800). Not judged, the re-linked chain adapts on.
  const std::string detect = "faults_detection: {give_up_after: 5}\n";
  const RunRecord clean = run_network_one(network("", detect), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord r = run_network_one(network("  - {kind: crash, sensor: 3, at_s: 500}", detect), Algorithm::kAdaptive,
                                      {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  size_t found = 0;  // the sweep whose sum first differs from the fault-free run's (1-based)
  while (found < r.history.size() && found < clean.history.size() &&
         r.history[found].objective == clean.history[found].objective)
    ++found;
  ++found;
  ASSERT_LT(found, r.history.size());
  double later = r.history[found].objective;
  for (size_t i = found; i < r.history.size(); ++i) later = std::min(later, r.history[i].objective);
  EXPECT_LT(r.history[found - 1].objective, later) << "sweep " << found << " is not the case this test is about";
  EXPECT_GT(r.iterations, static_cast<int>(found) - 1 + 20);  // past min_iterations from the re-opening
  const RunRecord own = run_reference(network("  - {kind: crash, sensor: 3, at_s: 0}"), Algorithm::kAdaptive).runs[0];
  EXPECT_LE(r.posterior_final, own.posterior_final);
}

TEST(Faults, ReferenceModeRefusesChannelFaultsNamingTheEntry) {
  const Scenario s =
      network("  - {kind: crash, sensor: 4, at_s: 0}\n  - {kind: silent, sensor: 2, from_s: 1, to_s: 2}");
  try {
    run_reference(s, Algorithm::kAdaptive);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("faults[1]"), std::string::npos) << e.what();
  }
}

TEST(Faults, ARestartedSensorRejoinsTheChainAndIsListedAsRestarted) {
  // Sensor 4 crashes at 300 s and comes back at 900 s, before its neighbours gave up on it: the
  // resent token reaches the fresh agent, which takes its turn. It is lost and restarted in the
  // report, its own report is taken again, and it senses.
  const std::string faults = "  - {kind: crash, sensor: 4, at_s: 300}\n  - {kind: restart, sensor: 4, at_s: 900}";
  const RunRecord r = run_network_one(network(faults), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord crashed =
      run_network_one(network("  - {kind: crash, sensor: 4, at_s: 300}"), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.lost_sensors.size(), 1u);
  ASSERT_EQ(r.restarted_sensors.size(), 1u);
  EXPECT_EQ(r.restarted_sensors[0], std::make_pair(4, 900.0));
  EXPECT_NE(r.message.find("sensor 4 restarted at 900 s"), std::string::npos) << r.message;
  const auto j = nlohmann::json::parse(json_of(r))["runs"][0]["lost_sensors"][0];
  EXPECT_EQ(j["id"], 4);
  EXPECT_EQ(j["lost_at_s"], 300.0);
  EXPECT_EQ(j["restarted_at_s"], 900.0);
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
  // Ten sensors sense at the end, against nine in the crash-only run.
  EXPECT_LT(r.posterior_final_without_robot, crashed.posterior_final_without_robot);
  EXPECT_LT(r.posterior_final, r.posterior_initial);
}

TEST(Faults, ASensorRestartedAfterItsNeighboursGaveUpIsTakenBack) {
  // Sensor 5 crashes at 50 s; its neighbours re-link past it (a give-up takes ~2 000 s); it comes
  // back at 6 000 s, announces itself and the chain takes it back: it moves again.
  const std::string faults = "  - {kind: crash, sensor: 5, at_s: 50}\n  - {kind: restart, sensor: 5, at_s: 6000}";
  const RunRecord r = run_network_one(network(faults), Algorithm::kDepth, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.restarted_sensors.size(), 1u);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.sim_time_end_s, 6000.0);
  // Its own report is taken: its final depth is where its turns after the restart took it.
  const RunRecord crashed =
      run_network_one(network("  - {kind: crash, sensor: 5, at_s: 50}"), Algorithm::kDepth, {}, wire::cdr_size);
  EXPECT_NE(r.sensors[4].z_m, crashed.sensors[4].z_m);
}

TEST(Faults, ASensorRestartedAfterTheStopIsHandedTheStop) {
  // Without a restart, sensor 3 crashed at 100 s: the network stops at ~4 600 s without it, and
  // the robot, which reaches it later, waits a give-up and goes on without it (~8 400 s). Back at
  // 5 000 s, after the stop: its predecessor hands it the stop, so it answers the robot.
  const std::string crash = "  - {kind: crash, sensor: 3, at_s: 100}";
  const RunRecord lost = run_network_one(network(crash), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord r = run_network_one(network(crash + "\n  - {kind: restart, sensor: 3, at_s: 5000}"),
                                      Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_NE(lost.message.find("robot went on without sensor 3"), std::string::npos) << lost.message;
  ASSERT_LT(lost.sim_time_converged_s, 5000.0);
  ASSERT_EQ(r.status, "degraded") << r.message;
  ASSERT_EQ(r.restarted_sensors.size(), 1u);
  EXPECT_EQ(r.message.find("robot went on without"), std::string::npos) << r.message;
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
  EXPECT_LT(r.sim_time_s, lost.sim_time_s - 2000.0);
  EXPECT_LT(r.posterior_final, r.posterior_initial);
}

TEST(Faults, RestartIsDeterministicForTanBugAndVoronoi) {
  const std::string faults = "  - {kind: crash, sensor: 4, at_s: 0}\n  - {kind: restart, sensor: 4, at_s: 5}";
  for (const Algorithm a : {Algorithm::kTanBug, Algorithm::kVoronoi}) {
    const RunRecord r = run_network_one(network(faults), a, {}, wire::cdr_size);
    ASSERT_EQ(r.status, "degraded") << r.message;
    EXPECT_EQ(r.robot_path.back().x_m, 165.0);
    EXPECT_EQ(json_of(r), json_of(run_network_one(network(faults), a, {}, wire::cdr_size)));
  }
}

TEST(Faults, ReferenceModeRefusesARestart) {
  const Scenario s = network("  - {kind: crash, sensor: 4, at_s: 0}\n  - {kind: restart, sensor: 4, at_s: 10}");
  EXPECT_THROW(run_reference(s, Algorithm::kAdaptive), ScenarioError);
}

TEST(Faults, FewerTriesBeforeAGiveUpFindALostSensorSooner) {
  // faults_detection.give_up_after: the default (30) is every resend; with 5 the neighbours of a
  // crashed sensor route round it after ~100 s instead of ~2 000 s.
  const std::string crash = "  - {kind: crash, sensor: 4, at_s: 300}";
  const RunRecord slow = run_network_one(network(crash), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord fast = run_network_one(network(crash, "faults_detection: {give_up_after: 5}\n"), Algorithm::kAdaptive,
                                         {}, wire::cdr_size);
  ASSERT_EQ(fast.status, "degraded") << fast.message;
  EXPECT_EQ(fast.robot_path.back().x_m, 165.0);
  EXPECT_LT(fast.sim_time_s, slow.sim_time_s / 2.0) << fast.sim_time_s << " vs " << slow.sim_time_s;
  // Without faults the key changes nothing that happens.
  EXPECT_EQ(json_of(run_network_one(network("", "faults_detection: {give_up_after: 5}\n"), Algorithm::kAdaptive, {},
                                    wire::cdr_size)),
            json_of(run_network_one(network(""), Algorithm::kAdaptive, {}, wire::cdr_size)));
}

/// The robot falls silent for `length_s` from a third of the way through its traversal of the
/// fault-free run (`clean`).
std::string silent_robot(const RunRecord& clean, double length_s) {
  std::ostringstream e;
  e.precision(17);
  const double from_s = clean.sim_time_dive_s + (clean.sim_time_s - clean.sim_time_dive_s) / 3.0;
  e << "  - {kind: silent, node: robot, from_s: " << from_s << ", to_s: " << from_s + length_s << "}";
  return e.str();
}

TEST(Faults, ASilentRobotResumesItsQueriesAfterTheWindow) {
  // ADAPTIVE and TANBUG: the robot's queries in the window never go on air, and what the sensors
  // send it there is lost; it resends with back-off, and once it hears again the run finishes
  // `ok` with nobody lost, later than the fault-free run (a window far shorter than a give-up).
  for (const Algorithm a : {Algorithm::kAdaptive, Algorithm::kTanBug}) {
    const RunRecord clean = run_network_one(network(""), a, {}, wire::cdr_size);
    ASSERT_EQ(clean.status, "ok");
    const RunRecord r = run_network_one(network(silent_robot(clean, 60.0)), a, {}, wire::cdr_size);
    EXPECT_EQ(r.status, "ok") << to_string(a) << ": " << r.message;
    EXPECT_TRUE(r.lost_sensors.empty());
    EXPECT_EQ(r.robot_path.back().x_m, 165.0);
    EXPECT_GT(r.sim_time_s, clean.sim_time_s) << to_string(a);
    EXPECT_EQ(json_of(r), json_of(run_network_one(network(silent_robot(clean, 60.0)), a, {}, wire::cdr_size)));
  }
}

TEST(Faults, ASilentVoronoiRobotChangesNothing) {
  // The VORONOI robot takes its plan over the surface link and sends nothing acoustic: a silent
  // window on its traversal leaves the report as it was, to the byte.
  const RunRecord clean = run_network_one(network(""), Algorithm::kVoronoi, {}, wire::cdr_size);
  ASSERT_EQ(clean.status, "ok");
  const RunRecord r = run_network_one(network(silent_robot(clean, 60.0)), Algorithm::kVoronoi, {}, wire::cdr_size);
  EXPECT_EQ(json_of(r), json_of(clean));
}

TEST(Faults, ARobotSilentLongerThanAGiveUpGoesOnWithoutTheSensorItAsked) {
  // ADAPTIVE, with give_up_after 3 (a give-up of ~100 s): a 600 s silence exhausts the robot's
  // query; it takes that sensor for lost, goes on, and the run completes `degraded`.
  const std::string fast = "faults_detection: {give_up_after: 3}\n";
  const RunRecord clean = run_network_one(network("", fast), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord r =
      run_network_one(network(silent_robot(clean, 600.0), fast), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "degraded") << r.message;
  EXPECT_NE(r.message.find("robot went on without sensor"), std::string::npos) << r.message;
  EXPECT_EQ(r.robot_path.back().x_m, 165.0);
}

/// A transport whose node's host is gone from the first step at or after `gone_at_s`.
class DyingTransport : public StepTransport {
 public:
  DyingTransport(StepTransport& inner, SimTime gone_at_s) : inner_(inner), gone_at_s_(gone_at_s) {}
  StepReply step(const StepRequest& r) override {
    if (r.time_s >= gone_at_s_) throw NodeGone("sensor gone");
    return inner_.step(r);
  }

 private:
  StepTransport& inner_;
  SimTime gone_at_s_;
};

/// Each agent behind its own host and loopback transport, as the emulator's proxies reach node
/// processes; `dies` wraps one node's transport so that its host is gone from a time on.
struct LoopbackNodes {
  std::vector<std::unique_ptr<AgentHost>> hosts;
  std::vector<std::unique_ptr<StepTransport>> transports;
  std::map<NodeId, StepTransport*> by_id;
  std::map<NodeId, Agent*> agents;
  std::optional<std::pair<NodeId, SimTime>> dies;  // node, from when

  void host(Agent& a) {
    hosts.push_back(std::make_unique<AgentHost>(a));
    transports.push_back(std::make_unique<LoopbackTransport>(*hosts.back()));
    if (dies && a.id() == dies->first)
      transports.push_back(std::make_unique<DyingTransport>(*transports.back(), dies->second));
    by_id[a.id()] = transports.back().get();
    agents[a.id()] = &a;
  }
  /// Hosts every node of `nodes` and returns the emulator's view of them (transport, initial motion).
  RemoteNodes remote(NetworkNodes& nodes) {
    for (auto& a : nodes.sensors) host(*a);
    if (nodes.robot) host(*nodes.robot);
    RemoteNodes r;
    r.transport = [this](NodeId id) -> StepTransport& { return *by_id.at(id); };
    r.initial_motion = [this](NodeId id) { return agents.at(id)->motion(); };
    return r;
  }
};

/// The run of `s` with sensor 6's host gone from `gone_at_s` on, as the emulator sees it (a
/// node process killed by hand), and the in-process run of `with_entry(t)`, the crash entry at
/// the time the first reports, must agree to the bit.
void expect_host_gone_equals_crash_entry(const Scenario& s, SimTime gone_at_s,
                                         const std::function<Scenario(const std::string&)>& with_entry) {
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  NetworkNodes nodes = make_nodes(plan);
  LoopbackNodes loopback;
  loopback.dies = {6, gone_at_s};
  RemoteNodes remote = loopback.remote(nodes);
  std::vector<NodeId> crashed;
  remote.crashed = [&](NodeId id, SimTime) { crashed.push_back(id); };
  remote.reports = [&](std::vector<SensorReport>& sr, std::optional<RobotReport>& rr, std::optional<PlannerReport>&) {
    for (auto& a : nodes.sensors) {
      if (a->id() != 6) sr.push_back(report_of(*a, plan));  // a killed process reports nothing
    }
    rr = report_of(*nodes.robot);
  };
  const RunRecord distributed = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size, &remote);
  ASSERT_EQ(distributed.status, "degraded") << distributed.message;
  ASSERT_EQ(distributed.lost_sensors.size(), 1u);
  EXPECT_EQ(crashed, std::vector<NodeId>{6});
  const double at = distributed.lost_sensors[0].second;
  EXPECT_GE(at, gone_at_s);
  std::ostringstream entry;
  entry.precision(17);
  entry << "  - {kind: crash, sensor: 6, at_s: " << at << "}";
  const RunRecord local = run_network_one(with_entry(entry.str()), Algorithm::kAdaptive, {}, wire::cdr_size);
  EXPECT_EQ(json_of(distributed), json_of(local));
}

/// The run of `s` (whose faults restart a sensor) through proxies, as the emulator steps it: at a
/// restart the "process" hosts a fresh restarted agent at the depth the proxy had, and the new
/// proxy's steps go on from the old one's. Equal to the in-process run to the bit.
void expect_restart_through_proxies_equals_in_process(const Scenario& s) {
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  NetworkNodes nodes = make_nodes(plan);
  std::vector<std::unique_ptr<Agent>> retired;
  LoopbackNodes loopback;
  RemoteNodes remote = loopback.remote(nodes);
  std::set<NodeId> gone;
  std::vector<std::pair<NodeId, std::uint32_t>> restarts;
  remote.crashed = [&](NodeId id, SimTime) { gone.insert(id); };
  remote.restart = [&](NodeId id, double depth_m, SimTime, std::uint32_t steps_before) {
    const size_t i = *plan.sensor_index(id);
    retired.push_back(std::move(nodes.sensors[i]));
    nodes.sensors[i] = make_restarted_sensor(plan, i, depth_m);
    loopback.host(*nodes.sensors[i]);
    gone.erase(id);
    restarts.emplace_back(id, steps_before);
    return nodes.sensors[i]->motion();
  };
  remote.reports = [&](std::vector<SensorReport>& sr, std::optional<RobotReport>& rr, std::optional<PlannerReport>&) {
    for (auto& a : nodes.sensors) {
      if (!gone.count(a->id())) sr.push_back(report_of(*a, plan));
    }
    rr = report_of(*nodes.robot);
  };
  const RunRecord distributed = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size, &remote);
  const RunRecord local = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(local.restarted_sensors.size(), 1u);
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_EQ(static_cast<int>(restarts[0].first), local.restarted_sensors[0].first);
  EXPECT_GT(restarts[0].second, 0u);  // the crashed proxy had stepped; the new one numbers on
  EXPECT_EQ(json_of(distributed), json_of(local));
}

TEST(Faults, ARestartThroughProxiesEqualsTheInProcessRun) {
  // What the emulator does at a restart (a new proxy, the restarted agent in a new host), on both
  // schedules, through loopback transports: the report is the in-process run's.
  expect_restart_through_proxies_equals_in_process(
      network("  - {kind: crash, sensor: 4, at_s: 300}\n  - {kind: restart, sensor: 4, at_s: 900}"));
  expect_restart_through_proxies_equals_in_process(
      network("  - {kind: crash, sensor: 4, at_s: 60}\n  - {kind: restart, sensor: 4, at_s: 400}", "", "parallel"));
}

TEST(Faults, ANodeWhoseHostIsGoneEqualsTheCrashEntryAtThatTime) {
  // As a node process killed by hand: the emulator's proxy finds it gone at a step; the report
  // says when, and the in-process run with that crash entry reproduces it to the bit.
  expect_host_gone_equals_crash_entry(network(""), 400.0, [](const std::string& f) { return network(f); });
}

// ---------------------------------------------------------------------------------------------
// The parallel schedule (docs/faults.md): missed heartbeats find a lost neighbour.

/// The same network on the parallel schedule.
Scenario parallel(const std::string& faults) { return network(faults, "", "parallel"); }

/// A parallel run in process with its agents at hand.
struct ParallelRun {
  Scenario scenario;
  std::unique_ptr<SensingObjective> objective;
  NetworkPlan plan;
  NetworkNodes nodes;
  std::vector<std::unique_ptr<Agent>> retired;  // crashed agents that a restart replaced
  SimResult result;
  RunRecord record;
  const ParallelSensorAgent& sensor(int id) const {
    return dynamic_cast<const ParallelSensorAgent&>(*nodes.sensors[static_cast<size_t>(id - 1)]);
  }
  /// Sensor `id` on the sequential schedule (the token chain).
  const SensorAgent& chain_sensor(int id) const {
    return dynamic_cast<const SensorAgent&>(*nodes.sensors[static_cast<size_t>(id - 1)]);
  }
};

/// A run of `scenario` in process with its agents at hand (either schedule).
std::unique_ptr<ParallelRun> run_with_agents(const Scenario& scenario, Algorithm algorithm = Algorithm::kAdaptive) {
  auto r = std::make_unique<ParallelRun>();
  r->scenario = scenario;
  r->objective = std::make_unique<SensingObjective>(r->scenario.column, r->scenario.covariance);
  r->plan = make_run_plan(r->scenario, *r->objective, algorithm, {}, wire::cdr_size);
  r->nodes = make_nodes(r->plan);
  SimOptions options;
  options.faults = r->scenario.faults;
  options.fault_seed = r->scenario.seed;
  options.on_restart = [&r](NodeId id, Point at, SimTime) -> Agent* {
    const size_t s = *r->plan.sensor_index(id);
    r->retired.push_back(std::move(r->nodes.sensors[s]));
    r->nodes.sensors[s] = make_restarted_sensor(r->plan, s, quantize_depth(at.z_m));
    return r->nodes.sensors[s].get();
  };
  NetworkSimulator sim(AcousticChannel(r->plan.config.channel, r->scenario.seed), r->plan.sizer(wire::cdr_size),
                       options);
  for (auto& a : r->nodes.sensors) sim.add_agent(a.get());
  if (r->nodes.robot) sim.add_agent(r->nodes.robot.get());
  r->result = sim.run();
  std::vector<SensorReport> reports;
  for (const auto& a : r->nodes.sensors) reports.push_back(report_of(*a, r->plan));
  std::optional<RobotReport> robot;
  if (r->nodes.robot) robot = report_of(*r->nodes.robot);
  r->record =
      make_network_record(r->scenario, algorithm, r->plan, reports, robot, std::nullopt, r->result, sim.ledger());
  // The in-process runner builds the same record.
  EXPECT_EQ(json_of(r->record), json_of(run_network_one(r->scenario, algorithm, {}, wire::cdr_size)));
  return r;
}

std::unique_ptr<ParallelRun> run_parallel_network(const std::string& faults,
                                                  Algorithm algorithm = Algorithm::kAdaptive) {
  return run_with_agents(parallel(faults), algorithm);
}

/// Who found sensor `id` lost, and when.
std::map<NodeId, SimTime> finders(const ParallelRun& r, NodeId id) {
  std::map<NodeId, SimTime> out;
  for (const auto& a : r.nodes.sensors) {
    for (const auto& l : dynamic_cast<const ParallelSensorAgent&>(*a).lost()) {
      if (l.first == id && !out.count(a->id())) out[a->id()] = l.second;
    }
  }
  return out;
}

/// A context that only records: the test sets the time.
struct ClockContext : AgentContext {
  SimTime t = 0.0;
  int sent = 0;
  SimTime now() const override { return t; }
  void send(const Frame&, Phase) override { ++sent; }
  void set_timer(std::uint32_t, SimTime) override {}
  void cancel_timer(std::uint32_t) override {}
  void send_surface(const Frame&) override {}
};

// The plan a sensor agent re-links away stays alive until its next callback begins, so a
// reference taken before a re-link is valid through the callback that re-links. Under ASan
// (deploy/fuzz.sh --tests) a plan freed at the re-link is a heap-use-after-free here.
TEST(Faults, ARelinkedAwayPlanLivesUntilTheNextCallback) {
  {
    const Scenario s = network("");
    const SensingObjective objective(s.column, s.covariance);
    const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
    ClockContext ctx;
    SensorAgent agent(plan, 4);  // sensor 5
    agent.on_start(ctx);
    DepthUpdate out;  // the token from sensor 1: sensors 2, 3 and 4 are gone (three re-links)
    out.iteration = 1;
    out.token_to = 5;
    out.entries = {{1, 1000}};
    agent.on_frame(Frame{1, kBroadcast, 1, out}, ctx);
    ASSERT_EQ(agent.lost().size(), 3u);
    const NetworkPlan& held = agent.plan();
    const std::vector<size_t> owners = held.owners;
    DepthUpdate back;  // the token back from sensor 8: sensors 6 and 7 are gone too
    back.iteration = 1;
    back.phase = static_cast<std::uint8_t>(TokenPhase::kWaypointsMove);
    back.token_to = 5;
    back.entries = {{8, 1000}};
    agent.on_frame(Frame{8, kBroadcast, 10, back}, ctx);
    ASSERT_EQ(agent.lost().size(), 5u);
    EXPECT_NE(&held, &agent.plan());
    EXPECT_EQ(held.owners, owners);  // the replaced plan, still whole
    EXPECT_NE(agent.plan().owners, owners);
  }
  {
    const Scenario s = network("", "", "parallel");
    const SensingObjective objective(s.column, s.covariance);
    const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
    ClockContext ctx;
    ParallelSensorAgent agent(plan, 4);  // sensor 5
    agent.on_start(ctx);
    ctx.t = 10.0 * ParallelSensorAgent::lost_after_s(plan);
    agent.on_timer(1, ctx);  // its round, having heard nobody: sensor 4 is lost
    ASSERT_EQ(agent.lost().size(), 1u);
    const NetworkPlan& held = agent.plan();
    const std::vector<size_t> owners = held.owners;
    DepthUpdate back;  // sensor 4 is heard again: it rejoins, and the re-linked plan is replaced
    back.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
    back.entries = {{4, 1000}};
    agent.on_frame(Frame{4, kBroadcast, 1, back}, ctx);
    EXPECT_NE(&held, &agent.plan());
    EXPECT_EQ(held.owners, owners);
    EXPECT_EQ(agent.plan().owners, plan.owners);
  }
}

// Only the robot's queries count on the token chain: a notice of a loss (want 2) from a sensor
// would cut the chain there. It is refused, and nothing is marked lost.
TEST(Faults, ANoticeFromAnyoneButTheRobotIsRefused) {
  const Scenario s = network("");
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  ClockContext ctx;
  SensorAgent agent(plan, 4);  // sensor 5
  agent.on_start(ctx);
  const int sent = ctx.sent;
  agent.on_frame(Frame{4, 5, 1, RobotQuery{kWantWaypointsAfterLoss, {}}}, ctx);
  agent.on_frame(Frame{kPlannerId, 5, 2, RobotQuery{kWantWaypoints, {}}}, ctx);
  EXPECT_EQ(agent.rejected(), 2);
  EXPECT_TRUE(agent.lost().empty());
  EXPECT_EQ(ctx.sent, sent);
}

/// The posterior error of the network with `killed` never there: the §5.9.5 missing-sensor
/// reference run (reference mode, crashed at 0 s).
double missing_reference(const std::vector<int>& killed, const std::string& schedule) {
  std::string faults;
  for (int k : killed) faults += "  - {kind: crash, sensor: " + std::to_string(k) + ", at_s: 0}\n";
  const Report r = run_reference(network(faults, "", schedule), Algorithm::kAdaptive);
  return r.runs.at(0).posterior_final;
}

std::string kills(const std::vector<int>& killed, int at_s) {
  std::string faults;
  for (int k : killed) {
    faults += "  - {kind: crash, sensor: " + std::to_string(k) + ", at_s: " + std::to_string(at_s) + "}\n";
  }
  return faults;
}

// A loss at a later iteration re-adapts as if the sensor had never been deployed (docs/faults.md,
// "the restart on the token chain"): after the sweep that re-links, every node goes back to its
// planned depth (the first sensor's waypoints too) and the controller steps with the live layout's
// normalization, so the rest of the run is the missing-sensor run's, N sweeps later, to the bit.
// Before, 25 of 190 such runs ended worse than their missing-sensor reference, by up to 0.0011
// (sensor 2; sensor 1 by 0.0040 with the restart alone).
TEST(Faults, ReferenceCrashAtAnIterationReAdaptsAsIfItHadNeverBeenThere) {
  for (const int killed : {1, 2, 5, 10}) {
    const RunRecord never = run_reference(network(kills({killed}, 0)), Algorithm::kAdaptive).runs[0];
    for (const int at : {2, 9, 20}) {
      const std::string fault =
          "  - {kind: crash, sensor: " + std::to_string(killed) + ", at_iteration: " + std::to_string(at) + "}";
      const RunRecord r = run_reference(network(fault), Algorithm::kAdaptive).runs[0];
      const std::string what = "sensor " + std::to_string(killed) + " at iteration " + std::to_string(at);
      ASSERT_EQ(r.status, "degraded") << what;
      EXPECT_EQ(r.iterations, at + never.iterations) << what;
      EXPECT_EQ(r.posterior_final, never.posterior_final) << what;
      EXPECT_EQ(r.sensing_points, never.sensing_points) << what;
      size_t live = 0;
      for (size_t k = 0; k < r.sensors.size(); ++k) {
        if (r.sensor_ids[k] == killed) continue;
        ASSERT_LT(live, never.sensors.size());
        EXPECT_EQ(r.sensors[k].z_m, never.sensors[live++].z_m) << what << ", sensor " << r.sensor_ids[k];
      }
    }
  }
}

// A loss found while the network adapts re-opens the convergence test (docs/faults.md,
// "re-opening the adaptation"): the sweeps go on under the re-linked chain until the test holds
// again, and the run ends within 0.002 of its missing-sensor reference (measured: 0.0025, 0.0044
// and 0.0059 below it). Without the re-opening these runs stopped at min_iterations or soon after,
// 0.0080 (sensor 7), 0.0037 (sensor 3) and 0.0223 (sensors 4 and 9) above it (bench/faults.sh).
TEST(Faults, ALateLossReOpensTheAdaptationOnTheTokenChain) {
  const std::vector<std::pair<std::vector<int>, int>> cases = {{{7}, 900}, {{3}, 600}, {{4, 9}, 900}};
  for (const auto& [killed, at_s] : cases) {
    const auto r = run_with_agents(network(kills(killed, at_s)));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    const double ref = missing_reference(killed, "");
    EXPECT_LE(r->record.posterior_final, ref + 0.002) << "killed " << killed[0] << " at " << at_s << " s";
    // The first sensor re-opened its test, and ran at least min_iterations sweeps after the loss.
    const SensorAgent& first = r->chain_sensor(1);
    EXPECT_GE(first.reopened(), 1);
    const int min_iterations = r->plan.params.min_iterations;
    EXPECT_GT(r->record.iterations, min_iterations + 10) << "killed " << killed[0] << " at " << at_s << " s";
  }
  // A loss after the stop of a sensor the robot has passed is found by nobody: nothing re-opens
  // (a loss ahead of the robot does: AnAfterStopLossAheadOfTheRobotReOpensWithWhatTheRobotHasFrozen).
  const auto after = run_with_agents(network(kills({2}, 1400)));
  ASSERT_EQ(after->record.status, "degraded");
  EXPECT_EQ(after->chain_sensor(1).reopened(), 0);
  EXPECT_EQ(after->record.iterations, run_with_agents(network(""))->record.iterations);
}

/// The waypoints sensors first … last - 1 (ids) own in the deployment plan, ascending.
std::vector<size_t> owned_by(const NetworkPlan& plan, int first, int last) {
  std::vector<size_t> out;
  for (int id = first; id < last; ++id) {
    const auto& owned = plan.shares[static_cast<size_t>(id - 1)].owned;
    out.insert(out.end(), owned.begin(), owned.end());
  }
  return out;
}

// After the stop (docs/faults.md, "After the stop"): sensor 7 dies at 1 400 s, ahead of the robot
// (it has the waypoints of sensors 1-4 then, 1-6 when it asks sensor 7). The robot gives up on it
// and tells sensor 8 (RobotQuery.want = 2); sensor 8 re-links and starts a sweep, and the network
// re-adapts (the first sensor re-opens its test) with the waypoints the robot has kept where they
// are. The run ends 0.0070 below sensor 7's missing-sensor reference (measured; without this it
// ended 0.0140 above it, bench/faults.sh): it must not be above it.
TEST(Faults, AnAfterStopLossAheadOfTheRobotReOpensWithWhatTheRobotHasFrozen) {
  const auto clean = run_with_agents(network(""));
  const auto r = run_with_agents(network(kills({7}, 1400)));
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  ASSERT_EQ(r->record.lost_sensors.size(), 1u);
  EXPECT_EQ(r->record.lost_sensors[0].first, 7);
  EXPECT_GE(r->chain_sensor(1).reopened(), 1);
  EXPECT_GT(r->record.iterations, clean->record.iterations + r->plan.params.min_iterations);
  // The told sensor re-linked around sensor 7 and adopted waypoints of it.
  const SensorAgent& told = r->chain_sensor(8);
  ASSERT_FALSE(told.lost().empty());
  EXPECT_EQ(told.lost().front().first, 7);
  EXPECT_GT(told.plan().shares[7].owned.size(), r->plan.shares[7].owned.size());
  // The robot ended its route, past sensor 7.
  ASSERT_FALSE(r->record.robot_path.empty());
  EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  // What the robot had before the loss, sensors 1-6's waypoints, is the fault-free run's to the
  // bit, in its path and in those sensors' final state: frozen while the network re-adapted.
  const std::vector<size_t> had = owned_by(r->plan, 1, 7);
  const auto& path = r->record.robot_path;
  const auto& clean_path = clean->record.robot_path;
  ASSERT_GT(path.size(), had.size());
  const size_t n = r->plan.sensor_count();
  for (size_t i = 0; i < had.size(); ++i) {
    EXPECT_EQ(path[i + 1].x_m, clean_path[i + 1].x_m) << "waypoint " << had[i];
    EXPECT_EQ(path[i + 1].z_m, clean_path[i + 1].z_m) << "waypoint " << had[i];
    const int owner = static_cast<int>(r->plan.owners[had[i]]) + 1;
    EXPECT_EQ(r->chain_sensor(owner).known_depth(n + had[i]), path[i + 1].z_m) << "waypoint " << had[i];
  }
  // Sensors behind the robot still moved (their own depths).
  bool moved = false;
  for (size_t s = 0; s < 6; ++s) moved = moved || r->record.sensors[s].z_m != clean->record.sensors[s].z_m;
  EXPECT_TRUE(moved);
  EXPECT_LE(r->record.posterior_final, missing_reference({7}, "")) << r->record.posterior_final;
}

// The told sensor answers the robot with an Ack while the network re-adapts (sweeps of the chain,
// far longer than a give-up), and hands over unasked at the stop: the robot waits for it and goes
// on without sensor 7 alone. With give_up_after 5 a give-up takes at most give_up_s (493 s here)
// and at least half that; the robot waited 1 146 s (measured), over two give-ups.
TEST(Faults, TheRobotWaitsForTheToldSensorWhileTheNetworkReAdapts) {
  const auto r = run_with_agents(network(kills({7}, 1400), "faults_detection: {give_up_after: 5}\n"));
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  const RobotAgent& robot = *r->nodes.robot;
  ASSERT_EQ(robot.lost().size(), 1u) << robot.message();
  EXPECT_EQ(robot.lost()[0].first, 7);
  // From the give-up on sensor 7 to the told sensor's hand-off (the first sensor's second stop)
  // lie several give-ups: the robot would have given up on sensor 8 by its resends alone.
  const SimTime gave_up = robot.lost()[0].second;
  const SimTime restopped = r->chain_sensor(1).converged_at();
  EXPECT_GT(restopped - gave_up, 2.0 * r->plan.give_up_s());
  EXPECT_GT(robot.arrived_at(), restopped);
  EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  EXPECT_LE(r->record.posterior_final, missing_reference({7}, ""));
}

// The last sensor (10) dies after the stop, alone or with sensor 9 (two in a row: the robot gives
// up on each, and the sensor it tells of 9 is gone too). With nobody after the last, the robot
// tells the last sensor that handed over (8 or 9), which takes every sensor after it for gone and
// re-opens. Measured: 0.0089 and 0.0254 below their missing-sensor references.
TEST(Faults, AfterTheStopTheLastSensorAndTwoInARowAreReAdaptedFor) {
  for (const std::vector<int>& killed : {std::vector<int>{10}, std::vector<int>{9, 10}}) {
    const auto r = run_with_agents(network(kills(killed, 1400)));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    EXPECT_EQ(r->record.lost_sensors.size(), killed.size());
    EXPECT_GE(r->chain_sensor(1).reopened(), 1) << "killed " << killed[0];
    EXPECT_EQ(r->nodes.robot->lost().size(), killed.size()) << r->nodes.robot->message();
    EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
    EXPECT_LE(r->record.posterior_final, missing_reference(killed, "")) << "killed " << killed[0];
  }
}

// max_iterations is the run's total: a network that stopped at it has no sweep left, so the told
// sensor re-links and hands over at once what it has, sensor 7's waypoints among them (at the
// depths it last heard), and nothing re-opens.
TEST(Faults, WithNoIterationsLeftTheToldSensorHandsOverWithoutReAdapting) {
  const auto clean = run_with_agents(network(""));
  const int used = clean->record.iterations;
  const auto r = run_with_agents(parse_scenario(R"(
seed: 1
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 4000, hops: 1, max_iterations: )" +
                                                    std::to_string(used) + R"(}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)" + std::string(kModem) + "\nfaults:\n" + kills({7}, 1400),
                                                "test"));
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  EXPECT_EQ(r->chain_sensor(1).reopened(), 0);
  EXPECT_EQ(r->record.iterations, used);
  // Sensor 7's waypoints are in the robot's path all the same.
  for (size_t w : r->plan.shares[6].owned) {
    const double x = r->plan.initial.waypoints[w].x_m;
    EXPECT_TRUE(std::any_of(r->record.robot_path.begin(), r->record.robot_path.end(),
                            [x](const Point& p) { return p.x_m == x; }))
        << "waypoint at " << x;
  }
}

// On the parallel schedule the lost sensor's neighbours re-open (Active again, a fresh rule and
// step caps, the adopted waypoints moved too), and so does every other live sensor: the loss
// wave (docs/faults.md) restarts the network from the plan. The run ends within 0.003 of its
// missing-sensor reference (measured with the wave: 0.0051 and 0.0028 below it; with the
// neighbours alone re-opening, 0.0001 above and 0.0016 below). Before the re-opening they went
// quiet again after patience turns without moving the adopted waypoints: 0.0094 and 0.0089 above it.
TEST(Faults, ParallelNeighboursOfALossReOpen) {
  for (int killed : {5, 2}) {
    const auto r = run_parallel_network(kills({killed}, 200));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    EXPECT_LE(r->record.posterior_final, missing_reference({killed}, "parallel") + 0.003) << "sensor " << killed;
    for (int nb : {killed - 1, killed + 1}) {
      EXPECT_GE(r->sensor(nb).logic().reopened(), 1) << "sensor " << nb;
    }
    // The wave: every live sensor re-opened (before it, the others stayed as they were), and all
    // ended Final.
    for (int other = 1; other <= 10; ++other) {
      if (other == killed) continue;
      EXPECT_GE(r->sensor(other).logic().reopened(), 1) << "sensor " << other;
      EXPECT_EQ(r->sensor(other).logic().state(), QuietState::kFinal) << "sensor " << other;
    }
  }
}

// A sensor dead from the start (docs/faults.md, "the loss wave"). Its neighbours adapt for
// lost_after_s() round its planned depth before they find it lost; re-adapting from there ended
// worse than the run without it: 0.0022, 0.0056, 0.0011, 0.0062 and 0.0020 above the
// missing-sensor reference for sensors 4 to 8 (bench/faults.sh ... parallel, t = 0). The finders
// now restart from the plan and their frames carry the count of losses they know of; every sensor
// that hears a higher count restarts too and passes it on. Measured: 0.0055 to 0.0068 below the
// reference; asserted: no worse than it. Every live sensor took the count (1) and re-opened.
TEST(Faults, ParallelASensorDeadFromTheStartIsNoWorseThanItsMissingSensorReference) {
  // Sensor 1, the first: within 0.001 of its reference (measured +0.0005; +0.0024 before the
  // names of the lost travelled: the sensors the count restarted kept the plan's normalization).
  // The rest of the gap is in the waypoints the robot gets (docs/faults.md).
  {
    const auto r = run_parallel_network(kills({1}, 0));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    EXPECT_LE(r->record.posterior_final, missing_reference({1}, "parallel") + 0.001);
  }
  for (int killed : {4, 5, 6, 7, 8}) {
    const auto r = run_parallel_network(kills({killed}, 0));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    const double ref = missing_reference({killed}, "parallel");
    EXPECT_LE(r->record.posterior_final, ref) << "sensor " << killed << ": " << r->record.posterior_final - ref;
    EXPECT_EQ(finders(*r, static_cast<NodeId>(killed)).size(), 2u) << "sensor " << killed;
    for (int other = 1; other <= 10; ++other) {
      if (other == killed) continue;
      EXPECT_GE(r->sensor(other).logic().reopened(), 1) << "sensor " << other;
      EXPECT_EQ(r->sensor(other).logic().state(), QuietState::kFinal) << "sensor " << other;
    }
    EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  }
}

// A sensor lost after its neighbours knew it Final (docs/faults.md, "after Final"): nobody
// watches it. The robot gives up on it, and its queries to the next sensor say so (RobotQuery.want
// = 2). That sensor re-links past it, re-opens and names it in its frames; the sensor before it
// hears that and re-opens too (it has handed its waypoints: it moves itself only). The told
// sensor hands the robot the lost sensor's waypoints with its own. Measured: 0.0015 (sensor 5),
// 0.0010 (sensor 7) and 0.0170 (sensors 4 and 5) below the missing-sensor reference; before, 0.0139,
// 0.0143 and 0.0335 above it (bench/faults.sh ... parallel, t = 300 s).
TEST(Faults, ParallelALossAfterFinalIsFoundByTheRobotsNotice) {
  const auto clean = run_parallel_network("");  // the same run up to the crash
  for (int killed : {5, 6}) {
    const auto r = run_parallel_network(kills({killed}, 300));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    // It and its neighbours were Final before the crash: nobody watched it.
    for (int s : {killed - 1, killed, killed + 1}) {
      EXPECT_GT(clean->sensor(s).final_at(), 0.0) << "sensor " << s;
      EXPECT_LT(clean->sensor(s).final_at(), 300.0) << "sensor " << s;
    }
    const auto& robot_lost = r->nodes.robot->lost();
    ASSERT_EQ(robot_lost.size(), 1u) << r->record.message;
    EXPECT_EQ(robot_lost[0].first, static_cast<NodeId>(killed));
    const SimTime gave_up = robot_lost[0].second;
    // Both neighbours re-linked past it after the robot's give-up: the next one on the robot's
    // notice, the one before on the next one's frames. Both re-opened and ended Final.
    EXPECT_TRUE(r->sensor(killed + 1).told());
    EXPECT_FALSE(r->sensor(killed - 1).told());
    const auto found = finders(*r, static_cast<NodeId>(killed));
    ASSERT_EQ(found.size(), 2u);
    for (int nb : {killed - 1, killed + 1}) {
      ASSERT_TRUE(found.count(static_cast<NodeId>(nb))) << "sensor " << nb;
      EXPECT_GE(found.at(static_cast<NodeId>(nb)), gave_up) << "sensor " << nb;
      EXPECT_GE(r->sensor(nb).logic().reopened(), 1) << "sensor " << nb;
      EXPECT_EQ(r->sensor(nb).logic().state(), QuietState::kFinal) << "sensor " << nb;
    }
    // The sensor before had handed its waypoints: they stayed where the robot went.
    EXPECT_TRUE(r->sensor(killed - 1).logic().waypoints_frozen());
    // The told sensor handed the lost sensor's waypoints: the robot went through each of them,
    // and through no waypoint twice.
    const size_t lost_index = static_cast<size_t>(killed - 1);
    const NetworkPlan& told = r->sensor(killed + 1).plan();
    std::map<double, int> visits;
    for (const Point& p : r->record.robot_path) ++visits[p.x_m];
    for (size_t w = 0; w < r->plan.owners.size(); ++w) {
      const double x = r->plan.initial.waypoints[w].x_m;
      EXPECT_LE(visits[x], 1) << "waypoint " << w;
      if (r->plan.owners[w] != lost_index) continue;
      EXPECT_EQ(told.owners[w], lost_index + 1) << "waypoint " << w;
      EXPECT_EQ(visits[x], 1) << "waypoint " << w;
    }
    EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
    EXPECT_LE(r->record.posterior_final, missing_reference({killed}, "parallel") + 0.0005) << "sensor " << killed;
  }
  // Two at once: the robot gives up on 4, then on 5; sensor 6 is told of 5 and waits to hear 4,
  // which it finds lost in turn, and hands the waypoints of both.
  const auto pair = run_parallel_network(kills({4, 5}, 300));
  ASSERT_EQ(pair->record.status, "degraded") << pair->record.message;
  EXPECT_EQ(pair->nodes.robot->lost().size(), 2u);
  EXPECT_TRUE(pair->sensor(6).told());
  for (size_t w = 0; w < pair->plan.owners.size(); ++w) {
    if (pair->plan.owners[w] == 3 || pair->plan.owners[w] == 4) {
      EXPECT_EQ(pair->sensor(6).plan().owners[w], 5u);
    }
  }
  EXPECT_EQ(pair->record.robot_path.back().x_m, 165.0);
  EXPECT_LE(pair->record.posterior_final, missing_reference({4, 5}, "parallel") + 0.0005);
}

/// A context that keeps what the agent sends.
struct KeepingContext : AgentContext {
  SimTime t = 0.0;
  std::vector<Frame> sent;
  SimTime now() const override { return t; }
  void send(const Frame& f, Phase) override { sent.push_back(f); }
  void set_timer(std::uint32_t, SimTime) override {}
  void cancel_timer(std::uint32_t) override {}
  void send_surface(const Frame&) override {}
};

/// A scenario's ADAPTIVE run plan with the objective it points into (neither copied nor moved).
struct PlanOf {
  explicit PlanOf(Scenario sc)
      : scenario(std::move(sc)),
        objective(scenario.column, scenario.covariance),
        plan(make_run_plan(scenario, objective, Algorithm::kAdaptive, {}, wire::cdr_size)) {}
  Scenario scenario;
  SensingObjective objective;
  NetworkPlan plan;
};

// The notice on the wire: a sensor that the robot's query tells (want = 2) re-links past the
// sensor before it and names it in token_to while it is not Final; a neighbour of the named
// sensor that hears this re-links past it too, and gives its waypoints to the sender. A sensor
// that hears itself named (alive, but the robot went past it) answers and freezes its waypoints.
TEST(Faults, ParallelTheRobotsNoticeTravelsInTokenTo) {
  const Scenario s = parallel("");
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  KeepingContext ctx;
  ParallelSensorAgent told(plan, 5);  // sensor 6
  told.on_start(ctx);
  told.on_frame(Frame{kRobotId, 6, 1, RobotQuery{2, {}}}, ctx);
  ASSERT_EQ(told.lost().size(), 1u);
  EXPECT_EQ(told.lost()[0].first, NodeId{5});
  EXPECT_TRUE(told.told());
  EXPECT_EQ(told.logic().live_prev(), std::optional<size_t>(3));
  for (size_t w = 0; w < plan.owners.size(); ++w) {
    if (plan.owners[w] == 4) {
      EXPECT_EQ(told.plan().owners[w], 5u) << "waypoint " << w;
    }
    if (plan.owners[w] < 4) {
      EXPECT_EQ(told.plan().owners[w], plan.owners[w]) << "waypoint " << w;
    }
  }
  // Its round: the frame names sensor 5 (it is Active, not Final).
  ctx.t = plan.tdma.round_start(1);
  told.on_timer(1, ctx);
  told.on_timer(2, ctx);
  const auto named = std::find_if(ctx.sent.begin(), ctx.sent.end(), [](const Frame& f) {
    const auto* u = std::get_if<DepthUpdate>(&f.payload);
    return u && u->token_to == 5;
  });
  ASSERT_NE(named, ctx.sent.end());
  // Sensor 4 hears it: sensor 5 is lost for it too, and its waypoints go to sensor 6.
  ParallelSensorAgent before(plan, 3);
  before.on_start(ctx);
  before.on_frame(*named, ctx);
  ASSERT_EQ(before.lost().size(), 1u);
  EXPECT_EQ(before.lost()[0].first, NodeId{5});
  EXPECT_EQ(before.logic().live_next(), std::optional<size_t>(5));
  for (size_t w = 0; w < plan.owners.size(); ++w) {
    if (plan.owners[w] == 4) {
      EXPECT_EQ(before.plan().owners[w], 5u) << "waypoint " << w;
    }
  }
  // Sensor 5, alive, hears itself named: its waypoints are sensor 6's now, and it answers.
  ParallelSensorAgent self(plan, 4);
  self.on_start(ctx);
  self.on_frame(*named, ctx);
  EXPECT_TRUE(self.lost().empty());
  EXPECT_TRUE(self.logic().waypoints_frozen());
  EXPECT_TRUE(self.plan().shares[4].owned.empty());
  // The name counts only from a chain neighbour: sensor 5 named by sensor 8 gives nothing away.
  DepthUpdate from_far = std::get<DepthUpdate>(named->payload);
  ParallelSensorAgent self_far(plan, 4);
  self_far.on_start(ctx);
  self_far.on_frame(Frame{8, kBroadcast, named->seq, from_far}, ctx);
  EXPECT_FALSE(self_far.logic().waypoints_frozen());
  EXPECT_EQ(self_far.plan().owners, plan.owners);
  // Sensor 5 is heard (it answers, alive): sensor 6 takes it back, and the robot's notice resent
  // before its Ack marks it lost no more.
  DepthUpdate alive;
  alive.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  alive.entries = {{5, 1000}};
  told.on_frame(Frame{5, kBroadcast, 50, alive}, ctx);
  ASSERT_EQ(told.logic().live_prev(), std::optional<size_t>(4));
  told.on_frame(Frame{kRobotId, 6, 2, RobotQuery{2, {}}}, ctx);
  EXPECT_EQ(told.logic().live_prev(), std::optional<size_t>(4));
  // A sensor two away (sensor 8) is no neighbour of sensor 5: nothing changes.
  ParallelSensorAgent far(plan, 7);
  far.on_start(ctx);
  far.on_frame(*named, ctx);
  EXPECT_TRUE(far.lost().empty());
  EXPECT_EQ(far.plan().owners, plan.owners);
}

// The loss wave on the wire: the finder's frames carry the count of losses it knows of in
// `iteration` (0 on this schedule otherwise). A sensor that hears a higher count restarts from
// the plan (its nodes back at their planned depths, Active, re-opened) and sends the count on in
// its next frame; an equal or lower count changes nothing. A restarted sensor takes the first
// count it hears as it is (it starts from where its winch stopped).
TEST(Faults, ParallelTheLossWaveTravelsInIteration) {
  const PlanOf p(parallel(""));
  const NetworkPlan& plan = p.plan;
  // Sensor 3 after a few rounds: it has moved.
  KeepingContext ctx;
  ParallelSensorAgent a(plan, 2);
  a.on_start(ctx);
  for (int r = 0; r < 6; ++r) {
    ctx.t = plan.tdma.round_start(2 * r);
    a.on_timer(1, ctx);
    a.on_timer(2, ctx);
  }
  ASSERT_GT(a.logic().turns(), 0);
  ASSERT_NE(a.logic().depth(2), plan.initial.sensors[2].z_m);
  for (const Frame& f : ctx.sent) {
    if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
      EXPECT_EQ(u->iteration, 0);  // no loss known: no count
    }
  }
  const int reopened = a.logic().reopened();
  DepthUpdate wave;
  wave.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  wave.entries = {{5, 1000}};
  wave.iteration = 1;
  a.on_frame(Frame{5, kBroadcast, 7, wave}, ctx);
  EXPECT_EQ(a.logic().depth(2), plan.initial.sensors[2].z_m);
  for (size_t w : plan.shares[2].owned) {
    EXPECT_EQ(a.logic().depth(plan.sensor_count() + w), plan.initial.waypoints[w].z_m) << "waypoint " << w;
  }
  EXPECT_EQ(a.logic().state(), QuietState::kActive);
  EXPECT_EQ(a.logic().reopened(), reopened + 1);
  EXPECT_TRUE(a.lost().empty());  // a count, not a name: it re-links past nobody
  // The same count again changes nothing.
  a.on_frame(Frame{5, kBroadcast, 8, wave}, ctx);
  EXPECT_EQ(a.logic().reopened(), reopened + 1);
  // Its next round sends the count on.
  ctx.sent.clear();
  ctx.t = plan.tdma.round_start(12);
  a.on_timer(1, ctx);
  a.on_timer(2, ctx);
  ASSERT_FALSE(ctx.sent.empty());
  const auto* out = std::get_if<DepthUpdate>(&ctx.sent.back().payload);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->iteration, 1);
  // A restarted sensor adopts the first count it hears: it stays at its winch's depth.
  auto back = ParallelSensorAgent::restarted(plan, 2, 17.0);
  back->on_start(ctx);
  back->on_frame(Frame{5, kBroadcast, 9, wave}, ctx);
  EXPECT_EQ(back->logic().depth(2), 17.0);
  EXPECT_EQ(back->logic().reopened(), 0);
}

// A loss wave that restarts a Final sensor whose hand-off to the robot was due (the robot had
// asked) answers that query with an Ack instead: not settled, ask again. Before, the query went
// unanswered and the robot waited for its resend.
TEST(Faults, ParallelARestartAcksTheQueryItsHandOffWasDueFor) {
  const PlanOf p(parallel(""));
  const NetworkPlan& plan = p.plan;
  KeepingContext ctx;
  ParallelSensorAgent a(plan, 4);  // sensor 5, colour 0
  a.on_start(ctx);
  DepthUpdate quiet;
  quiet.phase = static_cast<std::uint8_t>(TokenPhase::kQuiet);
  int r = 0;
  const auto round = [&]() {
    ctx.t = plan.tdma.round_start(2 * r++);
    for (const NodeId nb : {NodeId{4}, NodeId{6}}) {
      quiet.entries = {{nb, 1000}};
      a.on_frame(Frame{nb, kBroadcast, static_cast<std::uint16_t>(r), quiet}, ctx);
    }
    a.on_timer(1, ctx);
    a.on_timer(2, ctx);
  };
  while (a.logic().state() != QuietState::kFinal && r < 60) round();
  ASSERT_EQ(a.logic().state(), QuietState::kFinal);
  ASSERT_LE(a.logic().turns() + plan.params.min_iterations + plan.params.patience, plan.params.max_iterations);
  a.on_frame(Frame{kRobotId, 5, 42, RobotQuery{kWantWaypoints, {}}}, ctx);
  DepthUpdate wave = quiet;
  wave.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  wave.entries = {{6, 1000}};
  wave.iteration = 1;
  a.on_frame(Frame{6, kBroadcast, 99, wave}, ctx);
  ASSERT_EQ(a.logic().state(), QuietState::kActive);
  // Its news goes first (it moves again); the Ack in the first round without news, at the latest
  // once it is Final again. No hand-off: the robot has not asked again.
  ctx.sent.clear();
  bool acked = false, handed = false;
  for (int more = 0; more < 80 && !acked; ++more) {
    round();
    for (const Frame& f : ctx.sent) {
      if (const auto* k = std::get_if<Ack>(&f.payload)) acked = acked || (f.dst == kRobotId && k->seq == 42);
      handed = handed || std::holds_alternative<WaypointHandoff>(f.payload);
    }
  }
  EXPECT_TRUE(acked);
  EXPECT_FALSE(handed);
}

// The names of the lost on this schedule (docs/faults.md): a sensor that knows of a loss names one
// lost sensor in each DepthUpdate's objective_partial (its id; 0 otherwise, and always without
// faults), in rotation. Who hears a name it did not know takes the live layout's normalization
// (not a loss of its own: it re-links past nobody, starts no wave) and names it on.
// A name that is no sensor of the plan, or not a whole number, is refused.
TEST(Faults, ParallelTheLossWaveNamesTheLost) {
  const PlanOf p(parallel(""));
  const NetworkPlan& plan = p.plan;
  KeepingContext ctx;
  ParallelSensorAgent a(plan, 2);  // sensor 3
  a.on_start(ctx);
  const auto round = [&](int r) {
    ctx.t = plan.tdma.round_start(r);
    a.on_timer(1, ctx);
    a.on_timer(2, ctx);
  };
  for (int r = 0; r < 6; ++r) round(2 * r);
  for (const Frame& f : ctx.sent) {
    if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
      EXPECT_EQ(u->objective_partial, 0.0f);
    }
  }
  DepthUpdate named;
  named.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  named.entries = {{5, 1000}};
  named.iteration = 1;
  named.objective_partial = 1.5f;  // not a whole number
  a.on_frame(Frame{5, kBroadcast, 7, named}, ctx);
  named.objective_partial = 11.0f;  // no such sensor
  a.on_frame(Frame{5, kBroadcast, 8, named}, ctx);
  EXPECT_EQ(a.rejected(), 2);
  EXPECT_EQ(a.logic().normalization().h_max, plan.norm.h_max);
  named.objective_partial = 8.0f;
  a.on_frame(Frame{5, kBroadcast, 9, named}, ctx);
  EXPECT_EQ(a.rejected(), 2);
  std::vector<bool> eight(plan.sensor_count(), false);
  eight[7] = true;
  const Normalization live = make_normalization(*plan.objective, without_lost(plan.initial, eight));
  EXPECT_EQ(a.logic().normalization().h_max, live.h_max);
  EXPECT_EQ(a.plan().owners, plan.owners);  // the chain round sensor 8 is its neighbours' business
  EXPECT_TRUE(a.lost().empty());
  EXPECT_EQ(a.logic().reopened(), 1);  // the count's restart, once
  ctx.sent.clear();
  round(12);
  ASSERT_FALSE(ctx.sent.empty());
  const auto* out = std::get_if<DepthUpdate>(&ctx.sent.back().payload);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->objective_partial, 8.0f);
  EXPECT_EQ(out->iteration, 1);
  // Sensor 8 heard again (its own frame): it is back, and the name is dropped.
  DepthUpdate own;
  own.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  own.entries = {{8, 1000}};
  a.on_frame(Frame{8, kBroadcast, 3, own}, ctx);
  EXPECT_EQ(a.logic().normalization().h_max, plan.norm.h_max);
}

// The restart on the token chain (docs/faults.md): after the sweep that re-linked, the next
// sweep's outward token carries kRestartFromPlan and every live sensor goes back to its planned
// depth (its waypoints too, but the first sensor's) before it moves. The kills before the stop
// that ended worse than their own missing-sensor reference (bench/faults.sh, sequential: sensors
// 4 and 6 at 700 s, 4–6 at 800 s, 4–7 at 1 000 s; by up to 0.0013, on the rule's slow drift) end
// no worse than it: measured 0.0015 to 0.0060 below for these.
TEST(Faults, AfterALossBeforeTheStopTheChainRestartsFromThePlan) {
  for (const auto& [killed, at_s] : std::vector<std::pair<int, int>>{{4, 700}, {6, 700}, {5, 800}, {7, 1000}}) {
    const auto r = run_with_agents(network(kills({killed}, at_s)));
    ASSERT_EQ(r->record.status, "degraded") << r->record.message;
    const double ref = run_reference(network(kills({killed}, 0)), Algorithm::kAdaptive).runs[0].posterior_final;
    EXPECT_LE(r->record.posterior_final, ref) << "sensor " << killed << " at " << at_s << " s";
    for (int s = 1; s <= 10; ++s) {
      if (s == killed) continue;
      EXPECT_EQ(r->chain_sensor(s).restarts(), 1) << "sensor " << s << " (killed " << killed << ")";
    }
    EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  }
  // Without a loss nobody restarts.
  const auto clean = run_with_agents(network(""));
  for (int s = 1; s <= 10; ++s) EXPECT_EQ(clean->chain_sensor(s).restarts(), 0) << "sensor " << s;
}

/// A token of the chain from sensor `from` (at `depth_m`) to `to`, with `partial` and, after the
/// sender's entry, `names` (sensors named lost).
Frame token(NodeId from, NodeId to, TokenPhase phase, std::uint16_t iteration, std::uint16_t seq, float partial,
            const std::vector<DepthEntry>& names = {}, double depth_m = 10.0) {
  DepthUpdate u;
  u.iteration = iteration;
  u.phase = static_cast<std::uint8_t>(phase);
  u.token_to = to;
  u.objective_partial = partial;
  u.entries = {{from, depth_to_wire(depth_m)}};
  u.entries.insert(u.entries.end(), names.begin(), names.end());
  return Frame{from, kBroadcast, seq, u};
}

/// The last token in `ctx.sent` handed to `to`, or null.
const DepthUpdate* last_token_to(const KeepingContext& ctx, NodeId to) {
  for (auto f = ctx.sent.rbegin(); f != ctx.sent.rend(); ++f) {
    const auto* u = std::get_if<DepthUpdate>(&f->payload);
    if (u && u->token_to == to) return u;
  }
  return nullptr;
}

// On the wire: an outward token with kRestartFromPlan in objective_partial sends its receiver back
// to its planned depth before its step, and the receiver passes the mark on; any other value
// there changes nothing.
TEST(Faults, TheRestartTravelsInTheOutwardTokensPartial) {
  // Small steps, neither capped nor clamped at the bottom (k 20, max_step_m 50), so that a step
  // shows the depths it was taken from.
  const PlanOf p(parse_scenario(R"(
seed: 1
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 20, hops: 1, max_iterations: 100, max_step_m: 50}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)" + std::string(kModem) + "\n",
                                "uncapped"));
  const NetworkPlan& plan = p.plan;
  for (const float partial : {0.0f, 0.5f, kRestartFromPlan}) {
    KeepingContext ctx;
    SensorAgent a(plan, 3);  // sensor 4
    a.on_start(ctx);
    // Sweep 1: out from sensor 3, back from sensor 5.
    a.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 1, 0.0f), ctx);
    const DepthUpdate* first = last_token_to(ctx, 5);
    ASSERT_NE(first, nullptr);
    const double after_one = depth_from_wire(first->entries[0].depth_cm);
    ASSERT_NE(after_one, plan.initial.sensors[3].z_m);
    // Sensor 5 moved to 14 m in sweep 1 (seq: one past sensor 4's own token's).
    a.on_frame(token(5, 4, TokenPhase::kWaypointsMove, 1, 3, 0.5f, {}, 14.0), ctx);
    ASSERT_NE(last_token_to(ctx, 3), nullptr);
    // Sweep 2's outward token, with `partial`.
    ctx.sent.clear();
    a.on_frame(token(3, 4, TokenPhase::kSensorsMove, 2, 5, partial), ctx);
    const DepthUpdate* out = last_token_to(ctx, 5);
    ASSERT_NE(out, nullptr) << partial;
    const double z = depth_from_wire(out->entries[0].depth_cm);
    if (partial == kRestartFromPlan) {
      // One step from the plan with its neighbours at the plan too (sensor 5 restarts after it):
      // where its first turn took it, not a step with sensor 5 at 14 m.
      EXPECT_EQ(z, after_one);
      EXPECT_EQ(out->objective_partial, kRestartFromPlan);
      EXPECT_EQ(a.restarts(), 1);
    } else {
      EXPECT_NE(z, after_one) << partial;  // a second step, from where the first took it
      EXPECT_EQ(out->objective_partial, 0.0f) << partial;
      EXPECT_EQ(a.restarts(), 0) << partial;
    }
    for (const DepthEntry& e : out->entries) EXPECT_NE(e.depth_cm, kLostDepthCm) << partial;  // nobody lost
  }
}

// The sweep that re-linked names the lost on its way back: sensor 4 gives up on sensor 5, hands
// the token on to sensor 6, and its back token of that sweep (phase 2, kWaypointsMoveRelinked)
// lists sensor 5, so that the sensors before it, the first one included, know whom the restart is
// for. The outward token routed round the loss carries no name (the restart's does).
TEST(Faults, TheSweepThatReLinkedNamesTheLostOnItsWayBack) {
  const PlanOf p(network(""));
  const NetworkPlan& plan = p.plan;
  KeepingContext ctx;
  SensorAgent a(plan, 3);  // sensor 4
  a.on_start(ctx);
  a.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 1, 0.0f), ctx);
  const auto to = [&](NodeId who) { return last_token_to(ctx, who); };
  // Sensor 5 never answers: the resends, then the give-up.
  for (int i = 0; i < 200 && !to(6); ++i) {
    ctx.t += 100.0;
    a.on_timer(1, ctx);
  }
  const DepthUpdate* around = to(6);
  ASSERT_NE(around, nullptr);
  ASSERT_EQ(a.lost().size(), 1u);
  for (const DepthEntry& e : around->entries) EXPECT_NE(e.depth_cm, kLostDepthCm);
  a.on_frame(token(6, 4, TokenPhase::kWaypointsMove, 1, 40, 0.5f), ctx);
  const DepthUpdate* back = to(3);
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->phase, static_cast<std::uint8_t>(TokenPhase::kWaypointsMoveRelinked));
  ASSERT_FALSE(back->entries.empty());
  EXPECT_EQ(back->entries.back().node, 5);
  EXPECT_EQ(back->entries.back().depth_cm, kLostDepthCm);
}

// The names of the lost (docs/faults.md): the tokens of the sweep that re-linked and of the
// restart list the sensors their sender knows lost (a sensor entry with kLostDepthCm). A sensor
// that hears a name takes the live layout's plan and normalization, as the missing-sensor run
// has them, and its restart token names the sensor on; a token naming nobody changes nothing.
TEST(Faults, TheRestartTokensNameTheLost) {
  const PlanOf p(network(""));
  const NetworkPlan& plan = p.plan;
  std::vector<bool> seven(plan.sensor_count(), false);
  seven[6] = true;
  const Normalization live = make_normalization(*plan.objective, without_lost(plan.initial, seven));
  ASSERT_NE(live.h_max, plan.norm.h_max);
  KeepingContext ctx;
  SensorAgent a(plan, 3);  // sensor 4
  a.on_start(ctx);
  a.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 1, 0.0f, {}), ctx);
  EXPECT_EQ(a.normalization().h_max, plan.norm.h_max);
  a.on_frame(token(5, 4, TokenPhase::kWaypointsMove, 1, 3, 0.5f, {}), ctx);
  ctx.sent.clear();
  a.on_frame(token(3, 4, TokenPhase::kSensorsMove, 2, 5, kRestartFromPlan, {{7, kLostDepthCm}}), ctx);
  EXPECT_EQ(a.normalization().h_max, live.h_max);
  EXPECT_EQ(a.normalization().h_min, live.h_min);
  EXPECT_EQ(a.plan().owners, plan.relinked(seven).owners);  // sensor 7's waypoints: to 6 and 8
  EXPECT_TRUE(a.lost().empty());                            // named, not found: it re-linked past nobody
  ASSERT_FALSE(ctx.sent.empty());
  const auto* out = std::get_if<DepthUpdate>(&ctx.sent.back().payload);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->token_to, 5);
  ASSERT_FALSE(out->entries.empty());
  EXPECT_EQ(out->entries.back().node, 7);
  EXPECT_EQ(out->entries.back().depth_cm, kLostDepthCm);
  // A name of itself is no depth and no loss; a waypoint entry with the mark is no name (it is
  // deeper than the column: the frame is refused), nor is a name of no sensor of the plan.
  SensorAgent b(plan, 3);
  b.on_start(ctx);
  b.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 1, kRestartFromPlan, {{4, kLostDepthCm}}), ctx);
  EXPECT_EQ(b.normalization().h_max, plan.norm.h_max);
  EXPECT_EQ(b.rejected(), 0);
  b.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 2, kRestartFromPlan,
                   {{static_cast<std::uint16_t>(kWaypointFlag | 2), kLostDepthCm}}),
             ctx);
  EXPECT_EQ(b.rejected(), 1);
  b.on_frame(token(3, 4, TokenPhase::kSensorsMove, 1, 3, kRestartFromPlan, {{11, kLostDepthCm}}), ctx);
  EXPECT_EQ(b.rejected(), 2);
}

// The loss count is bounded: a frame with more than the packed codec carries (max_iterations +
// sensors + 1) is refused and restarts nobody, so one frame cannot push the count out of reach.
TEST(Faults, ParallelALossCountAboveTheBoundIsRefused) {
  const PlanOf p(parallel(""));
  const Scenario& s = p.scenario;
  const NetworkPlan& plan = p.plan;
  KeepingContext ctx;
  ParallelSensorAgent a(plan, 2);
  a.on_start(ctx);
  const auto bound = static_cast<std::uint16_t>(s.adaptive.max_iterations + 10 + 1);
  DepthUpdate u;
  u.phase = static_cast<std::uint8_t>(TokenPhase::kActive);
  u.entries = {{4, 1000}};
  u.iteration = static_cast<std::uint16_t>(bound + 1);
  a.on_frame(Frame{4, kBroadcast, 7, u}, ctx);
  EXPECT_EQ(a.rejected(), 1);
  EXPECT_EQ(a.logic().reopened(), 0);
  u.iteration = bound;  // the bound itself is a count like any other
  a.on_frame(Frame{4, kBroadcast, 8, u}, ctx);
  EXPECT_EQ(a.rejected(), 1);
  EXPECT_EQ(a.logic().reopened(), 1);
}

// A sensor cut off for long (a silent window longer than 3 lost_after_s) finds its neighbours,
// and theirs, lost one after the other while it hears nobody. It re-links past them but starts no
// loss wave: on its return its frames carry the count it heard before the window, and the rest of
// the network restarts from the plan once, for its own loss, not again for the cut-off sensor's
// finds.
TEST(Faults, ParallelACutOffSensorStartsNoSecondWave) {
  const auto r = run_parallel_network("  - {kind: silent, sensor: 7, from_s: 20, to_s: 2400}");
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  EXPECT_GE(r->sensor(7).lost().size(), 2u);  // it found its neighbours lost while cut off
  EXPECT_EQ(finders(*r, 7).size(), 2u);       // and they found it
  for (int other : {1, 2, 3, 4, 10}) {
    EXPECT_EQ(r->sensor(other).logic().reopened(), 1) << "sensor " << other;
  }
  EXPECT_GT(r->record.sim_time_end_s, 2400.0);  // it came back before the end
}

TEST(Faults, ParallelNeighboursFindACrashedSensorWithinTheBoundAndReLink) {
  const auto clean = run_parallel_network("");
  ASSERT_EQ(clean->record.status, "ok") << clean->record.message;
  const auto r = run_parallel_network("  - {kind: crash, sensor: 4, at_s: 100}");
  const RunRecord& rec = r->record;
  ASSERT_EQ(rec.status, "degraded") << rec.message;
  ASSERT_EQ(rec.lost_sensors.size(), 1u);
  EXPECT_EQ(rec.lost_sensors[0], std::make_pair(4, 100.0));
  EXPECT_EQ(rec.schedule, "parallel");
  // Its two neighbours find it themselves, no sooner than lost_after_s() after its last frame
  // (sent before 100 s) and no later than lost_after_s() and a cycle after the crash.
  const double bound = ParallelSensorAgent::lost_after_s(r->plan);
  const auto found = finders(*r, 4);
  ASSERT_EQ(found.size(), 2u);
  for (NodeId n : {NodeId{3}, NodeId{5}}) {
    ASSERT_TRUE(found.count(n)) << "sensor " << n;
    EXPECT_GT(found.at(n), bound);
    EXPECT_LE(found.at(n), 100.0 + bound + r->plan.tdma.cycle_s()) << "sensor " << n;
  }
  for (const auto& a : r->nodes.sensors) {
    const auto& p = dynamic_cast<const ParallelSensorAgent&>(*a);
    if (a->id() != 3 && a->id() != 5 && a->id() != 4) {
      EXPECT_TRUE(p.lost().empty()) << "sensor " << a->id();
    }
  }
  // Re-linked: 3 and 5 are neighbours, and sensor 4's waypoints belong to one of them.
  const NetworkPlan& p3 = r->sensor(3).plan();
  for (size_t w = 0; w < r->plan.owners.size(); ++w) {
    if (r->plan.owners[w] == 3) {
      EXPECT_TRUE(p3.owners[w] == 2 || p3.owners[w] == 4) << "waypoint " << w;
    }
  }
  EXPECT_TRUE(p3.shares[3].owned.empty());
  EXPECT_EQ(r->sensor(3).logic().live_next(), std::optional<size_t>(4));
  EXPECT_EQ(r->sensor(5).logic().live_prev(), std::optional<size_t>(2));
  // Termination still completes: every live sensor Final, the robot past sensor 4 at the end.
  for (const auto& a : r->nodes.sensors) {
    if (a->id() != 4) {
      EXPECT_EQ(dynamic_cast<const ParallelSensorAgent&>(*a).logic().state(), QuietState::kFinal);
    }
  }
  EXPECT_TRUE(r->result.all_done);
  ASSERT_FALSE(rec.robot_path.empty());
  EXPECT_EQ(rec.robot_path.back().x_m, 165.0);
  EXPECT_LT(rec.posterior_final, rec.posterior_initial);
  EXPECT_LT(rec.posterior_final, 0.70);  // the fault-free parallel run's, within a few hundredths
  // Repeated to the bit.
  EXPECT_EQ(json_of(rec), json_of(run_parallel_network("  - {kind: crash, sensor: 4, at_s: 100}")->record));
}

TEST(Faults, ParallelSurvivesTwoCrashesAndTheFirstSensor) {
  const auto two =
      run_parallel_network("  - {kind: crash, sensor: 4, at_s: 100}\n  - {kind: crash, sensor: 9, at_s: 100}");
  ASSERT_EQ(two->record.status, "degraded") << two->record.message;
  EXPECT_EQ(two->record.lost_sensors.size(), 2u);
  EXPECT_EQ(two->record.robot_path.back().x_m, 165.0);
  EXPECT_LT(two->record.posterior_final, two->record.posterior_initial);
  EXPECT_EQ(finders(*two, 9).size(), 2u);  // 8 and 10
  // Two neighbours at once: 3 and 6 are 45 m apart, out of range, so the chain is cut there
  // (each finds the far side gone at once) and each part finishes on its own.
  const auto pair =
      run_parallel_network("  - {kind: crash, sensor: 4, at_s: 100}\n  - {kind: crash, sensor: 5, at_s: 100}");
  ASSERT_EQ(pair->record.status, "degraded") << pair->record.message;
  EXPECT_EQ(pair->sensor(3).logic().live_next(), std::nullopt);
  EXPECT_EQ(pair->sensor(6).logic().live_prev(), std::nullopt);
  EXPECT_NE(pair->record.message.find("sensor 3 re-linked past sensor 6"), std::string::npos) << pair->record.message;
  EXPECT_EQ(pair->record.robot_path.back().x_m, 165.0);
  // The first sensor, before the start: sensor 2 becomes the first and hands over unasked.
  const auto first = run_parallel_network("  - {kind: crash, sensor: 1, at_s: 0}");
  ASSERT_EQ(first->record.status, "degraded") << first->record.message;
  EXPECT_EQ(first->sensor(2).logic().live_prev(), std::nullopt);
  EXPECT_EQ(first->record.robot_path.back().x_m, 165.0);
  EXPECT_LT(first->record.posterior_final, first->record.posterior_initial);
}

TEST(Faults, ParallelAlg1ReLinksAroundACrash) {
  const auto r = run_parallel_network("  - {kind: crash, sensor: 5, at_s: 50}", Algorithm::kDepth);
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  EXPECT_TRUE(r->record.converged);  // the live sensors all went quiet by their rule
  EXPECT_EQ(finders(*r, 5).size(), 2u);
  EXPECT_TRUE(r->result.all_done);
  // Sensors 4 and 6 moved on with each other as neighbours.
  const auto clean = run_parallel_network("", Algorithm::kDepth);
  EXPECT_NE(r->record.sensors[3].z_m, clean->record.sensors[3].z_m);
  EXPECT_NE(r->record.sensors[5].z_m, clean->record.sensors[5].z_m);
}

TEST(Faults, ParallelSilentWindowShortIsNothingLongRejoins) {
  const double bound = ParallelSensorAgent::lost_after_s(run_parallel_network("")->plan);
  // Shorter than the bound: nobody is lost, the run is ok.
  std::ostringstream shorter;
  shorter << "  - {kind: silent, sensor: 7, from_s: 60, to_s: " << 60.0 + 0.5 * bound << "}";
  const auto a = run_parallel_network(shorter.str());
  EXPECT_EQ(a->record.status, "ok") << a->record.message;
  for (const auto& s : a->nodes.sensors) EXPECT_TRUE(dynamic_cast<const ParallelSensorAgent&>(*s).lost().empty());
  // Longer: its neighbours find it lost, and it rejoins when it is heard again. The run is
  // degraded, says so, and ends with every sensor back on the deployment's chain.
  std::ostringstream longer;
  longer << "  - {kind: silent, sensor: 7, from_s: 60, to_s: " << 60.0 + 2.0 * bound << "}";
  const auto b = run_parallel_network(longer.str());
  ASSERT_EQ(b->record.status, "degraded") << b->record.message;
  EXPECT_TRUE(b->record.lost_sensors.empty());  // it did not crash
  EXPECT_NE(b->record.message.find("re-linked past sensor 7"), std::string::npos) << b->record.message;
  EXPECT_EQ(finders(*b, 7).size(), 2u);
  for (const auto& s : b->nodes.sensors) {
    const auto& p = dynamic_cast<const ParallelSensorAgent&>(*s);
    EXPECT_EQ(p.plan().owners, b->plan.owners) << "sensor " << s->id();
    EXPECT_EQ(p.logic().state(), QuietState::kFinal) << "sensor " << s->id();
  }
  EXPECT_EQ(b->record.robot_path.back().x_m, 165.0);
  EXPECT_EQ(json_of(b->record), json_of(run_parallel_network(longer.str())->record));
}

TEST(Faults, ParallelRestartAfterTheNeighboursFoundItLostRejoins) {
  // ADAPTIVE, parallel: sensor 4 crashes at 60 s; its neighbours 3 and 5 find it lost (275 s
  // later at most) and re-link; it restarts at 400 s, before the network has settled (the
  // fault-free run ends at ~435 s), announces itself, is taken back and settles with the others.
  const std::string crash = "  - {kind: crash, sensor: 4, at_s: 60}";
  const auto lost = run_parallel_network(crash);
  const auto r = run_parallel_network(crash + "\n  - {kind: restart, sensor: 4, at_s: 400}");
  const RunRecord& rec = r->record;
  ASSERT_EQ(rec.status, "degraded") << rec.message;
  ASSERT_EQ(rec.restarted_sensors.size(), 1u);
  EXPECT_EQ(rec.restarted_sensors[0], std::make_pair(4, 400.0));
  EXPECT_NE(rec.message.find("sensor 4 restarted at 400 s"), std::string::npos) << rec.message;
  ASSERT_EQ(finders(*r, 4).size(), 2u);  // 3 and 5 had found it lost
  EXPECT_LT(finders(*r, 4).at(3), 400.0);
  const ParallelSensorAgent& s4 = r->sensor(4);
  EXPECT_TRUE(s4.rejoined());
  EXPECT_EQ(s4.logic().state(), QuietState::kFinal);
  EXPECT_GT(s4.logic().turns(), 0);  // it worked again after its restart
  // Its neighbours took it back: it is their chain neighbour again, marked restarted, and owns no
  // waypoints in anyone's plan (the adopter keeps them).
  for (int n : {3, 5}) {
    const ParallelSensorAgent& p = r->sensor(n);
    EXPECT_TRUE(p.restarted_sensors()[3]) << "sensor " << n;
    EXPECT_EQ(n == 3 ? p.logic().live_next() : p.logic().live_prev(), std::optional<size_t>(3)) << "sensor " << n;
    EXPECT_TRUE(p.plan().shares[3].owned.empty()) << "sensor " << n;
    EXPECT_EQ(p.logic().state(), QuietState::kFinal) << "sensor " << n;
  }
  EXPECT_TRUE(s4.plan().shares[3].owned.empty());
  EXPECT_EQ(s4.plan().owners, r->sensor(3).plan().owners);
  EXPECT_TRUE(r->result.all_done);
  EXPECT_GT(rec.sim_time_end_s, 400.0);
  EXPECT_EQ(rec.robot_path.back().x_m, 165.0);
  // Its own report is taken: its depth is where its turns after the restart took it, not the
  // deployment's (the crash-only run reports the plan's), and it senses again.
  EXPECT_EQ(lost->record.sensors[3].z_m, 10.0);
  EXPECT_NE(rec.sensors[3].z_m, lost->record.sensors[3].z_m);
  EXPECT_LT(rec.posterior_final_without_robot, lost->record.posterior_final_without_robot);
  EXPECT_LT(rec.posterior_final, rec.posterior_initial);
  EXPECT_EQ(json_of(rec), json_of(run_parallel_network(crash + "\n  - {kind: restart, sensor: 4, at_s: 400}")->record));
}

TEST(Faults, ParallelRestartBeforeItWasFoundLostAndOfTheFirstSensor) {
  // Back before anyone found it lost (60 s < 275 s): nobody re-links past it; its neighbours
  // hear the join and mark it restarted, and it settles with them.
  const auto r =
      run_parallel_network("  - {kind: crash, sensor: 7, at_s: 60}\n  - {kind: restart, sensor: 7, at_s: 120}");
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  EXPECT_TRUE(finders(*r, 7).empty());
  EXPECT_TRUE(r->sensor(6).restarted_sensors()[6]);
  EXPECT_TRUE(r->sensor(8).restarted_sensors()[6]);
  for (const auto& a : r->nodes.sensors) {
    EXPECT_EQ(dynamic_cast<const ParallelSensorAgent&>(*a).logic().state(), QuietState::kFinal) << "sensor " << a->id();
  }
  EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  EXPECT_LT(r->record.posterior_final, r->record.posterior_initial);
  // The first sensor, lost and back: it takes part again (the robot still reaches the end).
  const auto first =
      run_parallel_network("  - {kind: crash, sensor: 1, at_s: 30}\n  - {kind: restart, sensor: 1, at_s: 350}");
  ASSERT_EQ(first->record.status, "degraded") << first->record.message;
  EXPECT_EQ(first->sensor(2).logic().live_prev(), std::optional<size_t>(0));
  EXPECT_EQ(first->sensor(1).logic().state(), QuietState::kFinal);
  EXPECT_EQ(first->record.robot_path.back().x_m, 165.0);
}

// The restart comes after the neighbours found sensor 5 lost (about 240 s) and before the run
// without it ends (385 s; 423 s before the loss wave restarted the network from the plan, when
// this restart was at 400 s).
TEST(Faults, ParallelAlg1RestartRejoins) {
  const std::string crash = "  - {kind: crash, sensor: 5, at_s: 50}";
  const auto lost = run_parallel_network(crash, Algorithm::kDepth);
  const auto r = run_parallel_network(crash + "\n  - {kind: restart, sensor: 5, at_s: 300}", Algorithm::kDepth);
  ASSERT_EQ(r->record.status, "degraded") << r->record.message;
  ASSERT_EQ(r->record.restarted_sensors.size(), 1u);
  EXPECT_EQ(finders(*r, 5).size(), 2u);
  EXPECT_TRUE(r->result.all_done);
  EXPECT_EQ(r->sensor(5).logic().state(), QuietState::kFinal);
  EXPECT_EQ(r->sensor(4).logic().live_next(), std::optional<size_t>(4));
  EXPECT_EQ(r->sensor(6).logic().live_prev(), std::optional<size_t>(4));
  EXPECT_NE(r->record.sensors[4].z_m, lost->record.sensors[4].z_m);
  EXPECT_GT(r->record.sim_time_end_s, 300.0);
}

TEST(Faults, ParallelLossBurstIsSurvived) {
  const auto clean = run_parallel_network("");
  const auto r = run_parallel_network("  - {kind: loss_burst, from_s: 50, to_s: 110, probability: 0.8}");
  EXPECT_EQ(r->record.status, "ok") << r->record.message;
  EXPECT_GT(r->record.ledger.frames_lost, clean->record.ledger.frames_lost);
  EXPECT_EQ(r->record.robot_path.back().x_m, 165.0);
  EXPECT_EQ(json_of(r->record),
            json_of(run_parallel_network("  - {kind: loss_burst, from_s: 50, to_s: 110, probability: 0.8}")->record));
}

TEST(Faults, ParallelReferenceCrashAtZeroIsTheMissingSensor) {
  // Reference mode's fault model: a crash at 0 is the §5.9.5 missing sensor, on this schedule too.
  const std::string yaml = R"(
seed: 1
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]MISSING}
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 4000, hops: 1, max_iterations: 100, schedule: parallel}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)";
  const auto with = [&](const std::string& missing, const std::string& faults) {
    std::string y = yaml;
    y.replace(y.find("MISSING"), 7, missing);
    return parse_scenario(y + faults, "parallel");
  };
  const Report a = run_reference(with(", missing: [4]", ""), Algorithm::kAdaptive);
  const Report b = run_reference(with("", "faults:\n  - {kind: crash, sensor: 4, at_s: 0}"), Algorithm::kAdaptive);
  ASSERT_EQ(b.runs.size(), 1u);
  EXPECT_EQ(b.runs[0].status, "degraded");
  EXPECT_EQ(b.runs[0].schedule, "parallel");
  ASSERT_EQ(b.runs[0].lost_sensors.size(), 1u);
  EXPECT_EQ(b.runs[0].lost_sensors[0].first, 4);
  EXPECT_EQ(b.runs[0].posterior_final, a.runs[0].posterior_final);
  EXPECT_EQ(b.runs[0].rounds_to_quiet, a.runs[0].rounds_to_quiet);
  EXPECT_GT(b.runs[0].rounds_to_quiet, 0);
}

TEST(Faults, ParallelHostGoneEqualsTheCrashEntryAtThatTime) {
  expect_host_gone_equals_crash_entry(parallel(""), 120.0, [](const std::string& f) { return parallel(f); });
}
}  // namespace
}  // namespace aquapath::core
