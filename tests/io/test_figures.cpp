// The SVG figures of a run: structure, placement and escaping, checked on the text itself.

#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "core/io/figures.h"
#include "test_support.h"

namespace aquapath::core {
namespace {

// Coordinates are written with 2 decimals: 0.006 px accepts that rounding and nothing coarser.
constexpr double kPixelTol = 0.006;

WaterColumn small_column() {
  WaterColumn c;
  c.depth_m = 30.0;
  c.grid_m = 1.0;
  c.x_min_m = 0.0;
  c.x_max_m = 60.0;
  return c;
}

CovarianceModel model() { return CovarianceModel(Sigmas{5, 4}, {}); }

RunRecord small_run() {
  RunRecord r;
  r.algorithm = "robot";
  r.converged = true;
  r.iterations = 2;
  r.sensor_ids = {1, 2, 3};
  r.sensors_initial = {{15, 10}, {30, 10}, {45, 10}};
  r.sensors = {{15, 5}, {30, 20}, {45, 12}};
  r.waypoints_initial = {{22.5, 10}, {37.5, 10}};
  r.sensing_points = {{22, 14}, {38, 8}};
  r.robot_path = {{0, 0}, {22, 14}, {38, 8}, {60, 0}};
  r.path_length_m = polyline_length_m(r.robot_path);
  r.history = {{0, 0.80, 1.0, 30.0, 0.0, 0.85}, {1, 0.70, 0.9, 32.0, 4.0, 0.80}, {2, 0.65, 0.85, 33.0, 1.0, 0.78}};
  r.posterior_initial = 0.85;
  r.posterior_final = 0.78;
  r.objective_initial = 0.80;
  r.objective_final = 0.65;
  return r;
}

size_t count(const std::string& s, const std::string& sub) {
  size_t n = 0;
  for (size_t at = s.find(sub); at != std::string::npos; at = s.find(sub, at + sub.size())) ++n;
  return n;
}

/// Every tag closed in order, no stray '<' or '&' in text: enough of XML well-formedness for SVG we
/// write.
::testing::AssertionResult well_formed(const std::string& svg) {
  std::vector<std::string> open;
  for (size_t i = 0; i < svg.size(); ++i) {
    if (svg[i] == '&') {
      const size_t semi = svg.find(';', i);
      const std::string entity = svg.substr(i, semi == std::string::npos ? 8 : semi - i + 1);
      if (!std::regex_match(entity, std::regex("&(amp|lt|gt|quot|apos|#[0-9]+);")))
        return ::testing::AssertionFailure() << "bad entity at " << i << ": " << entity;
      continue;
    }
    if (svg[i] != '<') continue;
    const size_t end = svg.find('>', i);
    if (end == std::string::npos) return ::testing::AssertionFailure() << "unterminated tag at " << i;
    const std::string tag = svg.substr(i + 1, end - i - 1);
    if (tag.find('<') != std::string::npos) return ::testing::AssertionFailure() << "'<' inside a tag at " << i;
    i = end;
    if (tag.back() == '/') continue;  // self-closing
    const bool closing = tag.front() == '/';
    const std::string name = tag.substr(closing ? 1 : 0, tag.find_first_of(" \n\t/", 1) - (closing ? 1 : 0));
    if (!closing) {
      open.push_back(name);
    } else if (open.empty() || open.back() != name) {
      return ::testing::AssertionFailure() << "</" << name << "> closes <" << (open.empty() ? "" : open.back()) << ">";
    } else {
      open.pop_back();
    }
  }
  if (!open.empty()) return ::testing::AssertionFailure() << "<" << open.back() << "> never closed";
  return ::testing::AssertionSuccess();
}

/// The elements whose text contains `marker`, in order.
std::vector<std::string> elements_with(const std::string& svg, const std::string& marker) {
  std::vector<std::string> out;
  for (size_t at = svg.find(marker); at != std::string::npos; at = svg.find(marker, at + 1)) {
    const size_t begin = svg.rfind('<', at);
    out.push_back(svg.substr(begin, svg.find('>', at) - begin + 1));
  }
  return out;
}

double attribute(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const size_t at = element.find(key);
  EXPECT_NE(at, std::string::npos) << name << " in " << element;
  return at == std::string::npos ? 0.0 : std::strtod(element.c_str() + at + key.size(), nullptr);
}

std::string points_of(const std::string& element) {
  const size_t at = element.find("points=\"") + 8;
  return element.substr(at, element.find('"', at) - at);
}

TEST(LayoutSvg, IsWellFormedSvg) {
  const std::string svg = layout_svg(small_run(), small_column(), model());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(svg.substr(svg.find_last_not_of('\n') - 5, 6), "</svg>");
  EXPECT_EQ(count(svg, "<g "), count(svg, "</g>"));
  EXPECT_TRUE(well_formed(svg));
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(LayoutSvg, OneFilledCirclePerFinalSensor) {
  const RunRecord run = small_run();
  const std::string svg = layout_svg(run, small_column(), model());
  const auto finals = elements_with(svg, "class=\"sensor-final\"");
  ASSERT_EQ(finals.size(), run.sensors.size());
  for (size_t i = 0; i < finals.size(); ++i) {
    EXPECT_EQ(finals[i].rfind("<circle", 0), 0u);
    EXPECT_NE(finals[i].find("data-id=\"" + std::to_string(run.sensor_ids[i]) + "\""), std::string::npos);
    EXPECT_EQ(finals[i].find("fill=\"none\""), std::string::npos) << "final sensors are filled";
  }
  const auto initials = elements_with(svg, "class=\"sensor-initial\"");
  ASSERT_EQ(initials.size(), run.sensors_initial.size());
  for (const auto& e : initials) EXPECT_NE(e.find("fill=\"none\""), std::string::npos) << "initial sensors are hollow";
  EXPECT_EQ(elements_with(svg, "class=\"waypoint-initial\"").size(), run.waypoints_initial.size());
  EXPECT_EQ(elements_with(svg, "class=\"sensing-point\"").size(), run.sensing_points.size());
}

TEST(LayoutSvg, RobotPathPolylineHasOnePointPerVertex) {
  const RunRecord run = small_run();
  const std::string svg = layout_svg(run, small_column(), model());
  const auto paths = elements_with(svg, "class=\"robot-path\"");
  ASSERT_EQ(paths.size(), 1u);
  const std::string pts = points_of(paths[0]);
  EXPECT_EQ(count(pts, ","), run.robot_path.size());
  EXPECT_EQ(count(pts, " ") + 1, run.robot_path.size());
  // Its first vertex is the start (0, 0): the top-left corner of the column.
  const ColumnFrame f = column_frame(small_column());
  EXPECT_NEAR(std::strtod(pts.c_str(), nullptr), f.x_px(0.0), kPixelTol);
  EXPECT_NEAR(std::strtod(pts.c_str() + pts.find(',') + 1, nullptr), f.y_px(0.0), kPixelTol);
}

TEST(LayoutSvg, SurfaceIsOnTop) {
  const RunRecord run = small_run();
  const WaterColumn column = small_column();
  const ColumnFrame f = column_frame(column);
  EXPECT_LT(f.y_px(0.0), f.y_px(column.depth_m));
  EXPECT_NEAR(f.x_px(column.x_max_m) - f.x_px(column.x_min_m), f.width_px, 1e-9);

  const std::string svg = layout_svg(run, column, model());
  const auto surface = elements_with(svg, "class=\"surface\"");
  ASSERT_EQ(surface.size(), 1u);
  EXPECT_NEAR(attribute(surface[0], "y1"), f.y_px(0.0), kPixelTol);
  // Final sensors sit at f.y_px(z): deeper is lower on the page.
  const auto finals = elements_with(svg, "class=\"sensor-final\"");
  ASSERT_EQ(finals.size(), 3u);
  for (size_t i = 0; i < finals.size(); ++i) {
    EXPECT_NEAR(attribute(finals[i], "cx"), f.x_px(run.sensors[i].x_m), kPixelTol);
    EXPECT_NEAR(attribute(finals[i], "cy"), f.y_px(run.sensors[i].z_m), kPixelTol);
  }
  EXPECT_LT(attribute(finals[0], "cy"), attribute(finals[1], "cy"));  // 5 m above 20 m
}

TEST(LayoutSvg, LegendAxesAndColourBarArePresentAndOffTheData) {
  const std::string svg = layout_svg(small_run(), small_column(), model());
  for (const char* label : {"initial sensor", "final sensor", "initial waypoint", "robot path", "sensing point",
                            "x (m)", "depth (m)", "posterior variance"})
    EXPECT_NE(svg.find(std::string(">") + label + "<"), std::string::npos) << label;
  EXPECT_EQ(count(svg, "class=\"legend\""), 1u);
  EXPECT_EQ(count(svg, "class=\"colour-bar\""), 1u);
  // The legend lies below the plot, so it never covers the map.
  const ColumnFrame f = column_frame(small_column());
  const std::string legend = svg.substr(svg.find("class=\"legend\""));
  const size_t at = legend.find("translate(");
  ASSERT_NE(at, std::string::npos);
  const double legend_y = std::strtod(legend.c_str() + legend.find(' ', at) + 1, nullptr);
  EXPECT_GT(legend_y, f.top_px + f.height_px + 20);
  // The title carries the run's numbers.
  EXPECT_NE(svg.find("posterior error 0.780 (initial 0.850"), std::string::npos);
}

TEST(LayoutSvg, LegendOmitsWhatTheRunDoesNotHave) {
  RunRecord run = small_run();
  run.robot_path.clear();
  run.sensing_points.clear();
  run.waypoints_initial.clear();
  const std::string svg = layout_svg(run, small_column(), model());
  EXPECT_EQ(svg.find(">robot path<"), std::string::npos);
  EXPECT_EQ(svg.find("class=\"robot-path\""), std::string::npos);
  EXPECT_NE(svg.find(">final sensor<"), std::string::npos);
  EXPECT_TRUE(well_formed(svg));
}

TEST(LayoutSvg, NoPointsGiveAUniformMapOfOneRunPerColumn) {
  // Without sensing points the variance is A everywhere: each grid column merges into one rect.
  RunRecord run;
  run.algorithm = "empty";
  const WaterColumn column = small_column();
  const std::string svg = layout_svg(run, column, model());
  const size_t begin = svg.find("class=\"variance-map\"");
  const std::string map = svg.substr(begin, svg.find("</g>", begin) - begin);
  EXPECT_EQ(count(map, "<rect"), Grid(column).nx());
  std::set<std::string> fills;
  for (const auto& rect : elements_with(map, "<rect")) fills.insert(rect.substr(rect.find("fill=")));
  EXPECT_EQ(fills.size(), 1u);
  EXPECT_TRUE(well_formed(svg));
}

TEST(LayoutSvg, TenSensorThesisRunStaysSmall) {
  RunRecord run = small_run();
  run.sensors.clear();
  run.sensors_initial.clear();
  run.sensor_ids.clear();
  for (int i = 1; i <= 10; ++i) {
    run.sensors.push_back({15.0 * i, i % 2 ? 5.0 : 25.0});
    run.sensors_initial.push_back({15.0 * i, 10.0});
    run.sensor_ids.push_back(i);
  }
  const std::string svg = layout_svg(run, test::thesis_column(10), model());
  EXPECT_LT(svg.size(), 1'000'000u);
  EXPECT_LE(count(svg, "<rect"), 165u * 30u + 10u);  // map runs, frame, background, colour bar
  EXPECT_EQ(elements_with(svg, "class=\"sensor-final\"").size(), 10u);
  EXPECT_TRUE(well_formed(svg));
}

TEST(LayoutSvg, EscapesTextFromTheRun) {
  RunRecord run = small_run();
  run.algorithm = "tan<bug> & \"friends\"";
  const std::string svg = layout_svg(run, small_column(), model());
  EXPECT_NE(svg.find("tan&lt;bug&gt; &amp; &quot;friends&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("tan<bug"), std::string::npos);
  EXPECT_TRUE(well_formed(svg));
  const std::string history = history_svg(run);
  EXPECT_NE(history.find("tan&lt;bug&gt; &amp;"), std::string::npos);
  EXPECT_TRUE(well_formed(history));
}

TEST(LayoutSvg, RejectsAnEmptyColumn) {
  WaterColumn column = small_column();
  column.x_max_m = column.x_min_m;
  EXPECT_THROW(column_frame(column), std::invalid_argument);
}

TEST(HistorySvg, DrawsBothSeriesWithOnePointPerIteration) {
  const RunRecord run = small_run();
  const std::string svg = history_svg(run);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_TRUE(well_formed(svg));
  EXPECT_EQ(count(svg, "<g "), count(svg, "</g>"));
  for (const char* series : {"series-objective\"", "series-posterior\""}) {
    const auto lines = elements_with(svg, series);
    ASSERT_EQ(lines.size(), 1u) << series;
    EXPECT_EQ(count(points_of(lines[0]), ","), run.history.size()) << series;
  }
  for (const char* label : {">iteration<", ">posterior error<", "objective H"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
}

TEST(HistorySvg, LowerValuesAreLowerOnThePage) {
  // The objective falls 0.80 -> 0.65: its polyline's y pixels must grow.
  const std::string svg = history_svg(small_run());
  const std::string pts = points_of(elements_with(svg, "series-objective\"")[0]);
  std::vector<double> ys;
  for (size_t at = pts.find(','); at != std::string::npos; at = pts.find(',', at + 1))
    ys.push_back(std::strtod(pts.c_str() + at + 1, nullptr));
  ASSERT_EQ(ys.size(), 3u);
  EXPECT_LT(ys[0], ys[1]);
  EXPECT_LT(ys[1], ys[2]);
}

TEST(HistorySvg, EmptyForFewerThanTwoEntries) {
  RunRecord run = small_run();
  run.history.resize(1);
  EXPECT_EQ(history_svg(run), "");
  run.history.clear();
  EXPECT_EQ(history_svg(run), "");
}

TEST(HistorySvg, ConstantSeriesStillGetARange) {
  RunRecord run = small_run();
  for (auto& h : run.history) h.posterior = 0.5;
  const std::string svg = history_svg(run);
  EXPECT_TRUE(well_formed(svg));
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

}  // namespace
}  // namespace aquapath::core
