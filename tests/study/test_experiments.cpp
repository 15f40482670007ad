#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/run/network_runner.h"
#include "core/study/experiments.h"
#include "core/study/reproduce_page.h"
#include "idl/wire.h"

namespace aquapath::core {
namespace {

const std::string kExperiments = std::string(AQUAPATH_SOURCE_DIR) + "/deploy/experiments";

/// A scratch folder with one experiment: ID.yaml and ID.json.
class Scratch {
 public:
  Scratch() : dir_(std::filesystem::temp_directory_path() / ("aquapath_exp_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }
  std::string dir() const { return dir_.string(); }

 private:
  std::filesystem::path dir_;
};

const char* kYaml = "sensors: {spacing_m: 15, depths_m: [10, 10, 10]}\nrobot_waypoints: {per_gap: 1}\n";

std::string load_error(const std::string& json) {
  Scratch s;
  s.write("x.yaml", kYaml);
  s.write("x.json", json);
  try {
    load_experiment(s.dir(), "x");
  } catch (const ExperimentError& e) {
    return e.what();
  }
  return "";
}

std::string valid(const std::string& extra) {
  return R"({"id": "x", "title": "t", "section": "5.5", "setup": "s", "algorithm": "layout",
             "columns": [{"name": "P", "metric": "posterior_final", "tolerance": 0.002}],
             "rows": [{"label": "a", "thesis": [0.8]}])" +
         extra + "}";
}

TEST(Experiments, DefinitionErrorsNameFileAndKey) {
  EXPECT_EQ(load_error(valid("")), "");
  auto has = [](const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
    EXPECT_NE(msg.find("x.json"), std::string::npos) << msg;
  };
  has(load_error(valid(R"(, "colour": 1)")), "colour: unknown key");
  has(load_error(R"({"id": "y", "title": "t", "section": "5", "setup": "s", "rows": []})"), "id: 'y' must equal");
  has(load_error(R"({"id": "x", "section": "5", "setup": "s"})"), "title: missing");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "layout",
                    "columns": [{"name": "P", "metric": "posterior"}], "rows": [{"label": "a"}]})"),
      "columns[0].metric: 'posterior' is not a metric");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "layout",
                    "rows": [{"label": "a", "set": {"adaptive.alfa": 0.1}}]})"),
      "rows[0].set.adaptive.alfa: not a scenario key");
  // A value the scenario table refuses: the row, then the key and the value.
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "layout",
                    "rows": [{"label": "a", "set": {"adaptive.alpha": 1.5}}]})"),
      "adaptive.alpha: 1.5 is out of range");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "fast",
                    "rows": [{"label": "a"}]})"),
      "algorithm: 'fast' is not one of");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "layout",
                    "columns": [{"name": "P", "metric": "posterior_final"}], "rows": [{"label": "a", "thesis": [1, 2]}]})"),
      "rows[0].thesis: must list one value");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "adaptive", "layouts": 5,
                    "vary": ["adaptive.alpha=0.1,0.2"],
                    "claims": [{"text": "c", "kind": "monotone", "metric": "iterations", "along": "adaptive.k", "direction": "increasing"}]})"),
      "claims[0].along: 'adaptive.k' must be V or a key of `vary`");
  has(load_error(R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "adaptive",
                    "grid": ["adaptive.alpha=0:2:1"]})"),
      "grid: grid adaptive.alpha: '2' is out of range");
  has(load_error("{not json"), "not valid JSON");
  has(load_error(valid(R"(, "mode": "radio")")), "mode: 'radio' is not one of: reference | network");
  has(load_error(valid(R"(, "extension": "yes")")), "extension: must be true");
  // Claims comparing grid points name the key they need and the values `vary` gives.
  auto claim = [](const std::string& vary, const std::string& c) {
    return R"({"id": "x", "title": "t", "section": "5", "setup": "s", "algorithm": "adaptive", "layouts": 2,
              "vary": [)" +
           vary + R"(], "claims": [{"text": "c", )" + c + "}]}";
  };
  const std::string schedule = R"("adaptive.schedule=sequential,parallel")";
  has(load_error(claim(schedule, R"("kind": "lower", "metric": "bytes_sent", "along": "channel.codec",
                                    "value": "packed", "than": "cdr")")),
      "claims[0].along: 'channel.codec' is not a key of `vary`");
  has(load_error(claim(schedule, R"("kind": "lower", "metric": "bytes_sent", "along": "adaptive.schedule",
                                    "value": "synchronous", "than": "sequential")")),
      "claims[0].value: 'synchronous' is not a value of adaptive.schedule in `vary` (sequential, parallel)");
  has(load_error(claim(schedule, R"("kind": "within", "metric": "posterior_final", "along": "adaptive.schedule",
                                    "value": "parallel", "than": "parallel")")),
      "claims[0].than: must differ from `value`");
  has(load_error(claim(schedule, R"("kind": "monotone", "metric": "iterations", "along": "adaptive.schedule",
                                    "direction": "increasing")")),
      "claims[0].along: 'adaptive.schedule' must be varied over at least two numbers");
  has(load_error(claim(schedule + R"(, "sensors.count=3,6")", R"("kind": "slower_growth", "metric": "sim_time_s",
                                    "along": "sensors.count", "by": "adaptive.schedule", "value": "parallel",
                                    "than": "sequential", "factor": 0)")),
      "claims[0].factor: must be a number > 0");
  has(load_error(claim(schedule, R"("kind": "faster", "metric": "sim_time_s")")), "claims[0].kind: 'faster'");
}

/// Writes one experiment into `s` (x.yaml, x.json) and loads it.
Experiment scratch_experiment(const Scratch& s, const std::string& yaml, const std::string& json) {
  s.write("x.yaml", yaml);
  s.write("x.json", json);
  return load_experiment(s.dir(), "x");
}

const char* kSmallNetwork =
    "seed: 1\nwater_column: {depth_m: 30, grid_m: 1}\ncovariance: {sigma_s: 5, sigma_d: 4}\n"
    "sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10]}\nrobot_waypoints: {per_gap: 1, depths_m: 10}\n"
    "algorithm: adaptive\nadaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 5, patience: 3, "
    "max_iterations: 60}\nchannel: {bit_rate_bps: 300, frame_overhead_bytes: 8, range_m: 40, codec: packed}\n";

// `mode: network` rows run the protocols over the simulated channel: a column reads the bytes
// and the time of the same run `run --mode network` makes; an extension's rows are shown, not judged.
TEST(Experiments, NetworkRowsReadTheLedger) {
  Scratch s;
  const Experiment e = scratch_experiment(s, kSmallNetwork, R"({"id": "x", "title": "t", "section": "5.9",
      "setup": "s", "extension": true, "mode": "network", "algorithm": "adaptive",
      "columns": [{"name": "B", "metric": "bytes_sent"}, {"name": "T", "metric": "sim_time_converged_s"}],
      "rows": [{"label": "sequential", "set": {"adaptive.schedule": "sequential"}},
               {"label": "parallel", "set": {"adaptive.schedule": "parallel"}}]})");
  ASSERT_TRUE(e.network && e.extension);
  EXPECT_THROW(run_experiment(e, ReproduceOptions{1, 0, {}}), std::invalid_argument);  // no frame sizer
  const ExperimentResult r = run_experiment(e, ReproduceOptions{2, 0, wire::cdr_size});
  ASSERT_EQ(r.rows.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const RunRecord direct = run_network_one(e.rows[i].scenario, Algorithm::kAdaptive, {}, wire::cdr_size);
    EXPECT_EQ(r.rows[i].cells[0].ours, static_cast<double>(direct.ledger.bytes_sent)) << r.rows[i].label;
    EXPECT_EQ(r.rows[i].cells[1].ours, direct.sim_time_converged_s) << r.rows[i].label;
    EXPECT_GT(r.rows[i].cells[0].ours, 0.0);
    EXPECT_EQ(r.rows[i].verdict, kShown);
  }
  ReproduceRun run;
  run.results = {r};
  EXPECT_NE(reproduce_html(run).find("this project&apos;s extension, not a thesis claim"), std::string::npos);
  EXPECT_EQ(reproduce_json(run)["experiments"][0]["mode"], "network");
}

// Claims over grid points of named values, in network mode: the verdicts and the numbers the page
// gives follow from the sweep's own per-layout values.
TEST(Experiments, ScheduleClaimsFollowThePairedValues) {
  Scratch s;
  const Experiment e = scratch_experiment(s, kSmallNetwork, R"({"id": "x", "title": "t", "section": "5.9",
      "setup": "s", "extension": true, "mode": "network", "algorithm": "adaptive", "layouts": 4,
      "vary": ["sensors.count=3,6", "adaptive.schedule=sequential,parallel"],
      "claims": [
        {"text": "fewer bytes", "kind": "lower", "metric": "bytes_sent", "along": "adaptive.schedule",
         "value": "parallel", "than": "sequential"},
        {"text": "same error", "kind": "within", "metric": "posterior_final", "along": "adaptive.schedule",
         "value": "parallel", "than": "sequential", "tolerance": 1e-9},
        {"text": "slower growth", "kind": "slower_growth", "metric": "frames_sent", "along": "sensors.count",
         "by": "adaptive.schedule", "value": "parallel", "than": "sequential"}]})");
  const ExperimentResult r = run_experiment(e, ReproduceOptions{2, 0, wire::cdr_size});
  ASSERT_TRUE(r.sweep);
  ASSERT_EQ(r.sweep->points.size(), 4u);  // count × schedule, count slowest
  ASSERT_EQ(r.claims.size(), 3u);
  const size_t bytes = metric_index("bytes_sent"), post = metric_index("posterior_final"),
               frames = metric_index("frames_sent");
  auto values = [&](size_t point, size_t m) { return r.sweep->points[point].runs.at(0).values[m]; };
  // lower: holds iff the paired CI of parallel − sequential is below 0 at both sizes.
  bool lower = true, within = true;
  for (size_t n : {0, 2}) {
    std::vector<double> d, e2;
    for (size_t l = 0; l < 4; ++l) {
      d.push_back(values(n + 1, bytes)[l] - values(n, bytes)[l]);
      e2.push_back(values(n + 1, post)[l] - values(n, post)[l]);
    }
    lower = lower && summarize(d).ci_hi < 0.0;
    within = within && summarize(e2).ci_lo >= -1e-9 && summarize(e2).ci_hi <= 1e-9;
  }
  EXPECT_EQ(r.claims[0].verdict, lower ? kHolds : kDoesNotHold);
  EXPECT_EQ(r.claims[1].verdict, within ? kHolds : kDoesNotHold);
  // slower_growth: the geometric mean growth factor of each schedule from 3 to 6 sensors, as printed.
  auto growth = [&](size_t small, size_t large) {
    double sum = 0.0;
    for (size_t l = 0; l < 4; ++l) sum += std::log(values(large, frames)[l] / values(small, frames)[l]);
    return std::exp(sum / 4.0);
  };
  const double par = growth(1, 3), seq = growth(0, 2);
  EXPECT_GT(seq, 1.0);  // more sensors, more frames
  char text[64];
  std::snprintf(text, sizeof text, "×%.2f against ×%.2f", par, seq);
  EXPECT_NE(r.claims[2].evidence.find(text), std::string::npos) << text << " not in " << r.claims[2].evidence;
  for (const CheckResult& c : r.claims) EXPECT_TRUE(c.verdict == kHolds || c.verdict == kDoesNotHold) << c.verdict;
  // In network mode the figures are line charts along sensors.count, bytes and time among them.
  bool bytes_chart = false;
  for (const PageFigure& f : r.figures) bytes_chart = bytes_chart || f.name == "x_line_bytes_sent.svg";
  EXPECT_TRUE(bytes_chart);
}

TEST(Experiments, UnknownIdIsRefused) {
  try {
    load_experiments(kExperiments, {"table-9-9"});
    ADD_FAILURE() << "no error";
  } catch (const ExperimentError& e) {
    EXPECT_NE(std::string(e.what()).find("--only table-9-9"), std::string::npos) << e.what();
  }
}

// Every shipped experiment loads and validates (its scenario and every row's keys).
TEST(Experiments, ShippedDefinitionsLoad) {
  const std::vector<Experiment> all = load_experiments(kExperiments, {});
  EXPECT_GE(all.size(), 20u);
  int tables = 0;
  for (const Experiment& e : all) tables += !e.tables.empty() && e.claims.empty();
  EXPECT_GE(tables, 13);  // Tables 5.1-5.13
}

// The goals of issue 12: Table 5.1's layouts 1 and 2 and Table 5.7's initial posterior errors
// reproduce within 0.002 (the thesis prints 3-4 decimals), and the page says so.
TEST(Experiments, TablesFiveOneAndFiveSevenReproduce) {
  const std::vector<Experiment> exps = load_experiments(kExperiments, {"table-5-1", "table-5-7"});
  const ExperimentResult t51 = run_experiment(exps[0], ReproduceOptions{2, 0, {}});
  ASSERT_EQ(t51.rows.size(), 4u);
  for (size_t row : {0, 1}) {
    for (const CellResult& c : t51.rows[row].cells) {
      ASSERT_TRUE(c.thesis);
      EXPECT_NEAR(c.ours, *c.thesis, 0.002);
      EXPECT_EQ(c.verdict, kReproduced);
    }
  }
  const ExperimentResult t57 = run_experiment(exps[1], ReproduceOptions{2, 0, {}});
  ASSERT_EQ(t57.rows.size(), 20u);
  for (const RowResult& r : t57.rows) {
    EXPECT_NEAR(r.cells[2].ours, *r.cells[2].thesis, 0.002) << r.label;  // Posterior Initial
    EXPECT_EQ(r.cells[2].verdict, kReproduced);
  }
  ReproduceRun run;
  run.results = {t51, t57};
  const std::string html = reproduce_html(run);
  EXPECT_NE(html.find("<section class=\"experiment\" id=\"table-5-1\""), std::string::npos);
  EXPECT_NE(html.find("<section class=\"experiment\" id=\"table-5-7\""), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  size_t figures = 0;
  for (size_t at = html.find("<figure class=\"fig\""); at != std::string::npos;
       at = html.find("<figure class=\"fig\"", at + 1)) {
    ++figures;
  }
  EXPECT_EQ(figures, t51.figures.size() + t57.figures.size());
  const nlohmann::json j = reproduce_json(run);
  EXPECT_EQ(j["experiments"][1]["rows"][0]["cells"][2]["verdict"], kReproduced);
}

// Columns name the run they read by algorithm: every planner's value at every V of the §5.10
// protocol is there, and differs between planners (they are different runs).
TEST(Experiments, ColumnsReadTheirRun) {
  const std::vector<Experiment> exps = load_experiments(kExperiments, {"table-5-13"});
  const ExperimentResult r = run_experiment(exps[0], ReproduceOptions{2, 0, {}});
  ASSERT_EQ(r.rows.size(), 3u);
  for (const RowResult& row : r.rows) {
    ASSERT_EQ(row.cells.size(), 6u);
    for (const CellResult& c : row.cells) EXPECT_TRUE(std::isfinite(c.ours)) << row.label;
    EXPECT_NE(row.cells[0].ours, row.cells[1].ours) << row.label;  // VORONOI's and TANBUG's paths
    EXPECT_GT(row.cells[0].ours, 100.0);                           // through 9 V sensing points over 135 m
  }
  ASSERT_EQ(r.trends.size(), 1u);
  EXPECT_NE(r.trends[0].evidence.find("1 of 1 series"), std::string::npos) << r.trends[0].evidence;
}

}  // namespace
}  // namespace aquapath::core
