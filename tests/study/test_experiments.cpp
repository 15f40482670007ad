#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/study/experiments.h"
#include "core/study/reproduce_page.h"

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
  const ExperimentResult t51 = run_experiment(exps[0], ReproduceOptions{2, 0});
  ASSERT_EQ(t51.rows.size(), 4u);
  for (size_t row : {0, 1}) {
    for (const CellResult& c : t51.rows[row].cells) {
      ASSERT_TRUE(c.thesis);
      EXPECT_NEAR(c.ours, *c.thesis, 0.002);
      EXPECT_EQ(c.verdict, kReproduced);
    }
  }
  const ExperimentResult t57 = run_experiment(exps[1], ReproduceOptions{2, 0});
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
  const ExperimentResult r = run_experiment(exps[0], ReproduceOptions{2, 0});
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
