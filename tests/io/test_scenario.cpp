// Scenario parsing and validation: every kind of bad value is refused with its key named.

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "core/io/scenario.h"
#include "core/model/posterior.h"

namespace aquapath::core {
namespace {

const std::string kMinimal = R"(
sensors: {spacing_m: 15, depths_m: [10, 10, 10]}
)";

std::string refusal(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expect_refused(const std::string& yaml, const std::string& key, const std::string& value = "") {
  const std::string msg = refusal(yaml);
  ASSERT_FALSE(msg.empty()) << "accepted: " << yaml;
  EXPECT_NE(msg.find(key), std::string::npos) << "message does not name " << key << ": " << msg;
  if (!value.empty()) {
    EXPECT_NE(msg.find(value), std::string::npos) << "message does not show " << value << ": " << msg;
  }
}

TEST(Scenario, DefaultFileLoadsWithThesisDefaults) {
  const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/default.yaml");
  EXPECT_EQ(s.layout.sensors.size(), 10u);
  EXPECT_EQ(s.layout.waypoints.size(), 27u);
  EXPECT_DOUBLE_EQ(s.layout.waypoints.front().x_m, 18.75);
  EXPECT_DOUBLE_EQ(s.column.x_max_m, 165.0);
  EXPECT_DOUBLE_EQ(s.adaptive.alpha, 0.1);
  EXPECT_EQ(s.algorithm, Algorithm::kAdaptive);
  ASSERT_TRUE(s.robot.start.has_value());
  EXPECT_DOUBLE_EQ(s.robot.end->x_m, 165.0);
}

TEST(Scenario, EveryShippedScenarioLoads) {
  for (const char* name : {"default", "thesis-5-9-5-missing", "thesis-5-9-6-roi", "thesis-5-7-zigzag"}) {
    EXPECT_NO_THROW(load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml")) << name;
  }
}

TEST(Scenario, MissingSensorsKeepTheirWaypoints) {
  const Scenario s = parse_scenario(
      "sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10], missing: [2]}\nrobot_waypoints: {per_gap: 1}\n", "t");
  ASSERT_EQ(s.layout.sensors.size(), 3u);
  EXPECT_EQ(s.layout.sensor_ids, (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(s.layout.waypoints.size(), 3u);  // 22.5, 37.5, 52.5 as in the full deployment
}

TEST(Scenario, PositionsAndPerWaypointDepths) {
  const Scenario s = parse_scenario(R"(
sensors: {positions: [{x_m: 10, z_m: 5}, {x_m: 30, z_m: 25}], count: 2}
robot_waypoints: {per_gap: 2, depths_m: [3, 4]}
)",
                                    "t");
  EXPECT_DOUBLE_EQ(s.layout.waypoints[1].z_m, 4.0);
  EXPECT_DOUBLE_EQ(s.column.x_max_m, 40.0);  // last sensor + the first sensor's margin
}

TEST(Scenario, RefusesBadValuesNamingTheKey) {
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, -1]}", "sensors.depths_m[1]", "-1");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 31]}", "sensors.depths_m[1]", "31");
  expect_refused(kMinimal + "covariance: {sigma_s: 0}", "covariance.sigma_s", "0");
  expect_refused(kMinimal + "covariance: {sigma_d: -2}", "covariance.sigma_d", "-2");
  expect_refused(kMinimal + "adaptive: {alpha: 1.5}", "adaptive.alpha", "1.5");
  expect_refused(kMinimal + "adaptive: {alpha: -0.1}", "adaptive.alpha");
  expect_refused(kMinimal + "adaptive: {hops: 0}", "adaptive.hops", "0");
  expect_refused(kMinimal + "adaptive: {hops: 1.5}", "adaptive.hops", "1.5");
  expect_refused(kMinimal + "adaptive: {schedule: random}", "adaptive.schedule", "random");
  expect_refused(kMinimal + "robot_waypoints: {depths_m: 40}", "robot_waypoints.depths_m", "40");
  expect_refused(kMinimal + "robot: {start: {x_m: 0, z_m: -3}}", "robot.start.z_m", "-3");
  expect_refused(kMinimal + "channel: {loss: {model: fixed, probability: 2}}", "channel.loss.probability", "2");
  expect_refused(kMinimal + "channel: {loss: {model: gaussian}}", "channel.loss.model", "gaussian");
  expect_refused(kMinimal + "algorithm: astar", "algorithm", "astar");
  expect_refused(kMinimal + "water_column: {depth_m: 0}", "water_column.depth_m");
}

TEST(Scenario, RefusesUnknownKeysAndWrongTypes) {
  expect_refused(kMinimal + "adaptive: {alpah: 0.1}", "adaptive.alpah", "unknown key");
  expect_refused(kMinimal + "colour: blue", "colour", "unknown key");
  expect_refused(kMinimal + "adaptive: {k: fast}", "adaptive.k", "fast");
  expect_refused(kMinimal + "adaptive: [1, 2]", "adaptive", "mapping");
  expect_refused(kMinimal + "channel: {ideal: maybe}", "channel.ideal", "maybe");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, ten]}", "sensors.depths_m[1]", "ten");
}

TEST(Scenario, RefusesListsThatDisagreeWithTheirCount) {
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10, 10], count: 4}", "sensors.count", "4");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10, 10]}\nrobot_waypoints: {per_gap: 1, depths_m: [1, 2, 3]}",
                 "robot_waypoints.depths_m", "3 depths for 2 waypoints");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10], missing: [3]}", "sensors.missing[0]", "3");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10], missing: [1, 2]}", "sensors.missing", "no sensor");
  expect_refused("seed: 1", "sensors", "missing");
}

/// YAML giving `value` to one key of the table: "a.b[].c" -> "a: {b: [{c: value}]}".
std::string yaml_with(const std::string& path, const std::string& value) {
  std::string out, close;
  size_t from = 0;
  while (true) {
    const size_t dot = path.find('.', from);
    std::string part = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    const bool list = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
    if (list) part.resize(part.size() - 2);
    if (dot == std::string::npos) return out + part + ": " + value + close;
    out += part + ": " + (list ? "[{" : "{");
    close = (list ? "}]" : "}") + close;
    from = dot + 1;
  }
}

/// The key as a message names it: the first element of a list.
std::string message_key(std::string path) {
  for (size_t at; (at = path.find("[]")) != std::string::npos;) path.replace(at, 2, "[0]");
  return path;
}

TEST(ScenarioKeys, EveryKeyIsDocumentedOnceAndAccepted) {
  const std::string table = scenario_keys_table(true);
  std::set<std::string> seen;
  for (const ScenarioKey& k : scenario_keys()) {
    EXPECT_TRUE(seen.insert(k.path).second) << k.path << " is described twice";
    EXPECT_FALSE(k.doc.empty()) << k.path << " has no doc line";
    EXPECT_NE(table.find("| `" + k.path + "` |"), std::string::npos) << k.path << " is not in the table";
    // A described key is never refused as unknown.
    EXPECT_EQ(refusal(yaml_with(k.path, "~")).find("unknown key"), std::string::npos) << k.path;
  }
  EXPECT_NE(scenario_keys_table(false).find("adaptive.tolerance"), std::string::npos);
  EXPECT_NE(table.find("| 1e-5 |"), std::string::npos) << "the default of adaptive.tolerance as written";
}

TEST(ScenarioKeys, DefaultsAreTheStructsDefaults) {
  // The table's defaults, parsed, give the components' own defaults, to the bit.
  const Scenario s = parse_scenario(kMinimal + "channel: {}", "t");
  EXPECT_EQ(s.adaptive.tolerance, AdaptiveParams{}.tolerance);
  EXPECT_EQ(s.adaptive.alpha, AdaptiveParams{}.alpha);
  EXPECT_EQ(s.adaptive.max_iterations, AdaptiveParams{}.max_iterations);
  EXPECT_EQ(s.tanbug.n_sense, TanBugParams{}.n_sense);
  EXPECT_EQ(s.tanbug.r_s_m, TanBugParams{}.r_s_m);
  EXPECT_EQ(s.voronoi.spacing_m, VoronoiOptions{}.spacing_m);
  EXPECT_EQ(s.robot.speed_mps, RobotConfig{}.speed_mps);
  ASSERT_TRUE(s.channel.has_value());
  EXPECT_EQ(s.channel->range_m, ChannelConfig{}.range_m);
  EXPECT_EQ(s.channel->snr_threshold_db, ChannelConfig{}.snr_threshold_db);
  EXPECT_EQ(s.channel->frame_overhead_bytes, ChannelConfig{}.frame_overhead_bytes);
  EXPECT_EQ(s.channel->loss, ChannelConfig{}.loss);
  EXPECT_EQ(s.channel->ideal, ChannelConfig{}.ideal);
}

TEST(ScenarioKeys, AValueOfTheWrongTypeNamesTheKey) {
  for (const ScenarioKey& k : scenario_keys()) {
    std::string bad;
    switch (k.type) {
      case KeyType::kNumber:
      case KeyType::kNumberOrList:
        bad = "deep";
        break;
      case KeyType::kInteger:
        bad = "1.5";
        break;
      case KeyType::kBool:
        bad = "maybe";
        break;
      case KeyType::kChoice:
        bad = "nonsense";
        break;
      case KeyType::kNumberList:
      case KeyType::kIntegerList:
        bad = "twelve";
        break;
      case KeyType::kMappingList:
        bad = "7";
        break;
    }
    expect_refused(yaml_with(k.path, bad), message_key(k.path), bad);
  }
}

TEST(ScenarioKeys, AValueOutOfRangeNamesTheKeyAndWhatIsAccepted) {
  int checked = 0;
  for (const ScenarioKey& k : scenario_keys()) {
    if (k.range.unbounded()) continue;
    const double bad = std::isinf(k.range.lo) ? k.range.hi + 1 : (k.range.lo_open ? k.range.lo : k.range.lo - 1);
    std::ostringstream text;
    text << bad;
    const bool list = k.type == KeyType::kNumberList || k.type == KeyType::kIntegerList;
    const std::string msg = refusal(yaml_with(k.path, list ? "[" + text.str() + "]" : text.str()));
    const std::string key = message_key(k.path) + (list ? "[0]" : "");
    EXPECT_NE(msg.find(key + ": " + text.str() + " is out of range: must be " + k.range.requirement()),
              std::string::npos)
        << k.path << ": " << msg;
    ++checked;
  }
  EXPECT_GT(checked, 25);
}

TEST(ScenarioKeys, ComponentsValidateTheirOwnStructsWithTheTablesRules) {
  ChannelConfig c;
  c.range_m = 0.0;  // one rule everywhere: a range must be > 0 (unlimited is `ideal`)
  ASSERT_TRUE(validate(c).has_value());
  EXPECT_EQ(validate(c)->field, "range_m");
  EXPECT_EQ(validate(c)->value, 0.0);
  expect_refused(kMinimal + "channel: {range_m: 0}", "channel.range_m", "0");
  AdaptiveParams a;
  a.max_iterations = 70000;
  EXPECT_EQ(validate(a).value_or(FieldError{}).field, "max_iterations");
  TanBugParams t;
  t.n_sense = 0;
  EXPECT_EQ(validate(t).value_or(FieldError{}).field, "n_sense");
  VoronoiOptions v;
  v.points_per_edge = 2;
  v.spacing_m = 3.0;
  EXPECT_EQ(validate(v).value_or(FieldError{}).field, "spacing_m");
  expect_refused(kMinimal + "voronoi: {points_per_edge: 2, spacing_m: 3}", "voronoi.spacing_m", "points_per_edge");
  RobotConfig r;
  r.end = Point{10.0, 31.0};
  EXPECT_EQ(validate(r, WaterColumn{}).value_or(FieldError{}).field, "end.z_m");
}

TEST(Scenario, WaypointsPerGapPlacesAsTheParserDoes) {
  const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/default.yaml");
  const Scenario same = with_waypoints_per_gap(s, s.waypoints_per_gap);
  ASSERT_EQ(same.layout.waypoints.size(), s.layout.waypoints.size());
  for (size_t i = 0; i < s.layout.waypoints.size(); ++i) {
    EXPECT_EQ(same.layout.waypoints[i].x_m, s.layout.waypoints[i].x_m) << i;  // exact: one function
  }
  EXPECT_EQ(with_waypoints_per_gap(s, 1).layout.waypoints.front().x_m, 22.5);
}

TEST(Scenario, PosteriorOfDefaultScenarioMatchesTable57) {
  const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/default.yaml");
  const PosteriorError pe(s.column, s.covariance);
  EXPECT_NEAR(pe.mean(s.layout.nodes()), 0.790, 5e-4);
  EXPECT_NEAR(pe.mean(s.layout.sensors), 0.873, 5e-4);
}

// Issue 13 (a fuzzer's finds): each of these printed null, crashed or exited 1 without a key.
TEST(Scenario, RefusesProblemsTooLargeToRepresent) {
  expect_refused("sensors: {spacing_m: 1e30, depths_m: [10, 10]}", "sensors.spacing_m", "1e+30");
  expect_refused(kMinimal + "covariance: {sigma_s: 1e-300}", "covariance.sigma_s", "1e-300");
  expect_refused(kMinimal + "covariance: {sigma_d: 1e300}", "covariance.sigma_d", "1e+300");
  expect_refused(kMinimal + "covariance: {amplitude: 1e-300}", "covariance.amplitude");
  expect_refused(kMinimal + "covariance: {regions: [{x_min_m: 0, x_max_m: 10, sigma_s: 1e-300}]}",
                 "covariance.regions[0].sigma_s");
  expect_refused(kMinimal + "water_column: {x_min_m: -1e300}", "water_column.x_min_m", "-1e+300");
  expect_refused(kMinimal + "water_column: {x_max_m: 1e19}", "water_column.x_max_m", "1e+19");
  expect_refused(kMinimal + "water_column: {depth_m: 1e6}", "water_column.depth_m");
  expect_refused(kMinimal + "channel: {loss: {model: snr, carrier_khz: 1.3e154}}", "channel.loss.carrier_khz");
  expect_refused(kMinimal + "channel: {loss: {model: snr, carrier_khz: 2000}}", "channel.loss.carrier_khz", "1000");
  expect_refused(kMinimal + "channel: {bit_rate_bps: 1e-300}", "channel.bit_rate_bps");
  expect_refused(kMinimal + "channel: {loss: {source_level_db: 1e300}}", "channel.loss.source_level_db");
  expect_refused(kMinimal + "robot: {speed_mps: 1e-300}", "robot.speed_mps");
  expect_refused(kMinimal + "tanbug: {interval_m: 1e-300}", "tanbug.interval_m");
  expect_refused(kMinimal + "voronoi: {spacing_m: 1e-300}", "voronoi.spacing_m");
  expect_refused(kMinimal + "robot: {start: {x_m: -5, z_m: 10}}", "robot.start.x_m", "-5");
  // Every x a node sends fits the wire: 65535 quanta of channel.x_quantum_m, decimetres by default.
  expect_refused("sensors: {positions: [{x_m: 7000, z_m: 10}]}", "sensors.positions[0].x_m", "7000");
  expect_refused("sensors: {positions: [{x_m: 7000, z_m: 10}]}", "channel.x_quantum_m", "at least 0.107 m");
  expect_refused("sensors: {spacing_m: 3000, depths_m: [10, 10, 10]}", "sensors.spacing_m", "6553.5");
  expect_refused("sensors: {spacing_m: 3000, depths_m: [10, 10, 10]}", "channel.x_quantum_m", "at least 0.138 m");
  expect_refused("sensors: {spacing_m: 7e6, depths_m: [10]}", "sensors.spacing_m", "7e+06");
  expect_refused(kMinimal + "robot: {end: {x_m: 7000, z_m: 10}}", "robot.end.x_m", "at least 0.107 m");
}

TEST(Scenario, XQuantumWidensTheWireAndIsCheckedAgainstTheLayout) {
  // 1 000 sensors 15 m apart (the last at 15 000 m): beyond the default decimetres, so refused with
  // the smallest quantum that fits; accepted with it and with any coarser one.
  std::string depths = "10";
  for (int i = 1; i < 1000; ++i) depths += ", 10";
  const std::string wide = "sensors: {spacing_m: 15, depths_m: [" + depths + "]}\nrobot_waypoints: {per_gap: 1}\n";
  expect_refused(wide, "channel.x_quantum_m", "0.1 m carries x up to 6553.5 m");
  expect_refused(wide, "channel.x_quantum_m", "set channel.x_quantum_m to at least 0.229 m");
  expect_refused(wide + "channel: {x_quantum_m: 0.228}", "channel.x_quantum_m", "0.228 m carries x up to 14942");
  const Scenario s = parse_scenario(wide + "channel: {x_quantum_m: 0.229}", "test");
  ASSERT_TRUE(s.channel.has_value());
  EXPECT_EQ(s.channel->x_quantum_m, 0.229);
  EXPECT_EQ(s.layout.sensors.back().x_m, 15000.0);
  EXPECT_EQ(parse_scenario(wide + "channel: {x_quantum_m: 1}", "test").channel->x_quantum_m, 1.0);
  // The default is decimetres, with or without a channel section; the quantum's own range.
  EXPECT_EQ(parse_scenario(kMinimal + "channel: {range_m: 40}", "test").channel->x_quantum_m, 0.1);
  expect_refused(kMinimal + "channel: {x_quantum_m: 0}", "channel.x_quantum_m", "0");
  expect_refused(kMinimal + "channel: {x_quantum_m: 11}", "channel.x_quantum_m", "11");
}

TEST(Scenario, RefusesGridsBeyondTheCellBudgetNamingTheKey) {
  // 6500 x 30000 cells of 1 cm: 2e9, beyond the 1e7 budget, refused before allocating.
  expect_refused("water_column: {depth_m: 300, grid_m: 0.01}\nsensors: {spacing_m: 3000, depths_m: [10, 10]}\n",
                 "water_column.grid_m", "1e7");
  expect_refused(kMinimal + "water_column: {grid_m: 0.001}", "water_column.grid_m", "0.001");
  // Positive x extent, but not one grid line.
  expect_refused("water_column: {x_min_m: 15, x_max_m: 15.0000000000001}\nsensors: {positions: [{x_m: 15, z_m: 1}]}",
                 "water_column.grid_m", "at least 1");
}

TEST(Scenario, RefusesLayoutsBeyondThePosteriorBudgetNamingTheKey) {
  // 200 sensors 30 m apart with 100 waypoints per gap: 20100 points. The local form holds a band
  // of the points within 8.94 σs of one; with σs = 1000 m that is all of them, and a window of
  // all 20100 per block: ~8.9e8 doubles.
  std::string depths;
  for (int i = 0; i < 200; ++i) depths += (i ? ", " : "") + std::string("10");
  const std::string sensors =
      "covariance: {sigma_s: 1000, sigma_d: 4}\nsensors: {spacing_m: 30, depths_m: [" + depths + "]}\n";
  expect_refused("water_column: {depth_m: 30, grid_m: 0.25}\n" + sensors + "robot_waypoints: {per_gap: 100}\n",
                 "robot_waypoints.per_gap", "2^29");
  expect_refused(sensors + "robot_waypoints: {per_gap: 1}\ncomparison: {per_gap: [1, 100]}\n", "comparison.per_gap[1]",
                 "2^29");
  // With the thesis' σs = 5 m the same layout is local and small (issue 10: it was refused when the
  // posterior was dense, ~2e10 doubles).
  const std::string thesis_sensors = "sensors: {spacing_m: 30, depths_m: [" + depths + "]}\n";
  EXPECT_EQ(
      refusal("water_column: {depth_m: 30, grid_m: 0.25}\n" + thesis_sensors + "robot_waypoints: {per_gap: 100}\n"),
      "");
  // ... while every shipped scenario passes with a wide margin.
  for (const char* name : {"default", "scale-50", "scale-200", "thesis-5-10", "thesis-5-9-5-missing",
                           "thesis-5-9-6-roi", "thesis-5-7-zigzag"}) {
    const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
    const auto [nx, nz] = Grid::axis_counts(s.column);
    EXPECT_LE(nx * nz * 100.0, Grid::kMaxCells) << name;
    const double points = static_cast<double>(s.layout.nodes().size());
    EXPECT_LE(PosteriorError::doubles_needed(points, nx * nz) * 5.0, PosteriorError::kMaxDoubles) << name;
  }
}

TEST(Scenario, RefusesDuplicateKeysNamingBothLines) {
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10]}\nseed: 1\nseed: 2\n", "seed", "lines 2 and 3");
  expect_refused("sensors:\n  spacing_m: 15\n  depths_m: [10, 10]\n  spacing_m: 20\n", "sensors.spacing_m",
                 "lines 2 and 4");
  expect_refused(kMinimal + "robot: {start: {x_m: 0, x_m: 1, z_m: 10}}", "robot.start.x_m", "duplicate");
}

TEST(Scenario, RefusesMoreThanOneDocument) {
  expect_refused(kMinimal + "---\n" + kMinimal, "test.yaml", "2 YAML documents");
}

TEST(Scenario, RefusesStreamsYamlCppLoopsOn) {
  // yaml-cpp 0.7's LoadAll never returned on these (tests/fuzz/corpus/fuzz_scenario/yaml-cpp-*):
  // each is refused at once, naming the file.
  for (const std::string& text : {std::string(","), std::string(",\x84\0\n", 4), std::string("[1, ,\n")}) {
    EXPECT_THROW(
        {
          try {
            parse_scenario(text, "test.yaml");
          } catch (const ScenarioError& e) {
            EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
            throw;
          }
        },
        ScenarioError);
  }
}

TEST(Scenario, RefusesANonScalarKeyNamingTheMapping) {
  expect_refused(kMinimal + "? [a, b]\n: 1\n", "(top level)", "not a key name");
  expect_refused(kMinimal + "adaptive:\n  ? [a, b]\n  : 1\n", "adaptive", "not a key name");
}

TEST(Scenario, AWholeNumberBeyondTheCapSaysTheCap) {
  const std::string msg = refusal(kMinimal + "seed: 9000000000000001");
  EXPECT_NE(msg.find("seed"), std::string::npos) << msg;
  EXPECT_NE(msg.find("9e15"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("not a whole number"), std::string::npos) << msg;
  EXPECT_NO_THROW(parse_scenario(kMinimal + "seed: 9000000000000000", "t"));
}

TEST(Scenario, APositionNeedsBothCoordinates) {
  expect_refused("sensors: {positions: [{}]}", "sensors.positions[0].x_m", "missing");
  expect_refused("sensors: {positions: [{x_m: 15}]}", "sensors.positions[0].z_m", "missing");
  expect_refused("sensors: {positions: [{z_m: 10}]}", "sensors.positions[0].x_m", "missing");
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

TEST(Scenario, FaultsAreReadInTheSimulatorsTerms) {
  const Scenario s = parse_scenario(kMinimal + R"(faults:
  - {kind: crash, sensor: 2, at_s: 300}
  - {kind: silent, sensor: 1, from_s: 100, to_s: 400}
  - {kind: silent, node: robot, from_s: 5, to_s: 6}
  - {kind: loss_burst, from_s: 100, to_s: 200, probability: 0.8}
)",
                                    "test");
  ASSERT_EQ(s.faults.size(), 4u);
  EXPECT_EQ(s.faults[0].kind, NodeFault::Kind::kCrash);
  EXPECT_EQ(s.faults[0].node, 2u);
  EXPECT_EQ(s.faults[0].from_s, 300.0);
  EXPECT_EQ(s.faults[1].kind, NodeFault::Kind::kSilent);
  EXPECT_EQ(s.faults[1].to_s, 400.0);
  EXPECT_EQ(s.faults[2].node, kRobotId);
  EXPECT_EQ(s.faults[3].kind, NodeFault::Kind::kLossBurst);
  EXPECT_EQ(s.faults[3].probability, 0.8);
}

TEST(Scenario, BadFaultsAreRefusedNamingTheKey) {
  expect_refused(kMinimal + "faults: [{kind: explode, sensor: 1, at_s: 1}]", "faults[0].kind", "explode");
  expect_refused(kMinimal + "faults: [{sensor: 1, at_s: 1}]", "faults[0].kind");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 1}]", "faults[0].at_s");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 99, at_s: 1}]", "faults[0].sensor", "99");
  expect_refused(kMinimal + "faults: [{kind: crash, at_s: 1}]", "faults[0]");
  expect_refused(kMinimal + "faults: [{kind: silent, sensor: 1, from_s: 5, to_s: 5}]", "faults[0].to_s", "5");
  expect_refused(kMinimal + "faults: [{kind: loss_burst, from_s: 1, to_s: 2, probability: 1.5}]",
                 "faults[0].probability", "1.5");
  expect_refused(kMinimal + "faults: [{kind: loss_burst, sensor: 1, from_s: 1, to_s: 2, probability: 0.5}]",
                 "faults[0].sensor");
  // A restart needs an earlier crash of that sensor, with no restart since.
  expect_refused(kMinimal + "faults: [{kind: restart, sensor: 1, at_s: 9}]", "faults[0].at_s", "no crash before");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 1, at_s: 9}, {kind: restart, sensor: 1, at_s: 9}]",
                 "faults[1].at_s");
  expect_refused(kMinimal +
                     "faults: [{kind: crash, sensor: 1, at_s: 1}, {kind: restart, sensor: 1, at_s: 2}, "
                     "{kind: restart, sensor: 1, at_s: 3}]",
                 "faults[2].at_s");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 1, at_s: 1}, {kind: restart, node: robot, at_s: 2}]",
                 "faults[1].node");
  expect_refused(
      kMinimal + "faults: [{kind: crash, sensor: 1, at_s: 1}, {kind: restart, sensor: 1, at_s: 3, from_s: 2}]",
      "faults[1].from_s");
}

TEST(Scenario, ACrashAtAnIterationIsReadAndItsBadFormsRefusedNamingTheKey) {
  const Scenario s = parse_scenario(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: 7}]", "test");
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].kind, NodeFault::Kind::kCrash);
  EXPECT_EQ(s.faults[0].node, 2u);
  EXPECT_EQ(s.faults[0].at_iteration, 7);
  EXPECT_EQ(s.faults[0].from_s, 0.0);
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: 0}]", "faults[0].at_iteration", "0");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: 2.5}]", "faults[0].at_iteration", "2.5");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: 65536}]", "faults[0].at_iteration");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: three}]", "faults[0].at_iteration");
  // Exactly one of at_s and at_iteration; only a sensor's crash has one.
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_s: 5, at_iteration: 3}]", "faults[0]",
                 "exactly one of at_s");
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2}]", "faults[0].at_s", "at_iteration");
  expect_refused(kMinimal + "faults: [{kind: crash, node: robot, at_iteration: 3}]", "faults[0].at_iteration",
                 "sensor only");
  expect_refused(kMinimal + "faults: [{kind: silent, sensor: 2, from_s: 1, to_s: 2, at_iteration: 3}]",
                 "faults[0].at_iteration", "does not apply");
  expect_refused(kMinimal + "faults: [{kind: loss_burst, from_s: 1, to_s: 2, probability: 0.5, at_iteration: 3}]",
                 "faults[0].at_iteration");
  // A restart needs a crash by time; the parallel schedule has no sweep iterations.
  expect_refused(kMinimal + "faults: [{kind: crash, sensor: 2, at_iteration: 3}, {kind: restart, sensor: 2, at_s: 50}]",
                 "faults[1].at_s", "no crash before");
  expect_refused(kMinimal + "faults: [{kind: restart, sensor: 2, at_iteration: 3}]", "faults[0].at_iteration");
  expect_refused(kMinimal + "adaptive: {schedule: parallel}\nfaults: [{kind: crash, sensor: 2, at_iteration: 3}]",
                 "faults[0].at_iteration", "parallel");
}

TEST(Scenario, GiveUpAfterIsReadAndBounded) {
  EXPECT_EQ(parse_scenario(kMinimal, "t").give_up_after, 30);
  EXPECT_EQ(parse_scenario(kMinimal + "faults_detection: {give_up_after: 4}", "t").give_up_after, 4);
  expect_refused(kMinimal + "faults_detection: {give_up_after: 0}", "faults_detection.give_up_after", "0");
  expect_refused(kMinimal + "faults_detection: {give_up_after: 31}", "faults_detection.give_up_after", "31");
}

TEST(Scenario, ARestartFollowsACrashOfTheSameSensor) {
  const Scenario s = parse_scenario(kMinimal +
                                        "faults: [{kind: crash, sensor: 1, at_s: 1}, {kind: restart, sensor: 1, at_s: "
                                        "5}, {kind: crash, sensor: 1, at_s: 7}, {kind: restart, sensor: 1, at_s: 9}]",
                                    "t");
  ASSERT_EQ(s.faults.size(), 4u);
  EXPECT_EQ(s.faults[1].kind, NodeFault::Kind::kRestart);
  EXPECT_EQ(s.faults[1].node, 1);
  EXPECT_EQ(s.faults[1].from_s, 5.0);
  EXPECT_EQ(s.faults[3].from_s, 9.0);
}

}  // namespace
}  // namespace aquapath::core
