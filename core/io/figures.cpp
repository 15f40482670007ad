#include "core/io/figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "core/model/posterior.h"

namespace aquapath::core {

namespace {

constexpr const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";

// Layout figure geometry, pixels.
constexpr double kLayoutWidthPx = 1000.0;
constexpr double kLayoutLeftPx = 72.0;
constexpr double kLayoutRightPx = 118.0;  // colour bar, its ticks and its label
constexpr double kLayoutTopPx = 58.0;
constexpr double kLayoutBottomPx = 88.0;  // x ticks, x label, legend row
constexpr double kMinPlotHeightPx = 220.0;
constexpr double kMaxPlotHeightPx = 440.0;

// Colour map quantization: 64 levels look continuous and let equal neighbours merge into runs.
constexpr int kColourLevels = 64;

/// A number with at most `decimals` decimals, trailing zeros dropped; never "-0", never NaN.
std::string num(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

/// A number with exactly `decimals` decimals, for values read side by side in a title.
std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct Rgb {
  double r, g, b;
};

/// Viridis, approximated by 9 stops interpolated linearly in sRGB.
Rgb viridis(double t) {
  static constexpr std::array<Rgb, 9> kStops{{{0x44, 0x01, 0x54},
                                              {0x47, 0x2c, 0x7a},
                                              {0x3b, 0x52, 0x8b},
                                              {0x2c, 0x72, 0x8e},
                                              {0x21, 0x91, 0x8c},
                                              {0x28, 0xae, 0x80},
                                              {0x5e, 0xc9, 0x62},
                                              {0xad, 0xdc, 0x30},
                                              {0xfd, 0xe7, 0x25}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * static_cast<double>(kStops.size() - 1);
  const auto i = std::min(static_cast<size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  const Rgb& a = kStops[i];
  const Rgb& b = kStops[i + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)};
}

std::string hex(const Rgb& c) {
  char buf[8];
  auto byte = [](double v) { return static_cast<unsigned>(std::lround(std::clamp(v, 0.0, 255.0))); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

/// 1, 2 or 5 times a power of ten, near span / target.
double nice_step(double span, int target) {
  const double raw = span / std::max(target, 1);
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

/// Multiples of `step` in [lo, hi].
std::vector<double> ticks_in(double lo, double hi, double step) {
  std::vector<double> out;
  const double first = std::ceil(lo / step - 1e-9);
  for (int k = 0; k < 1000; ++k) {
    const double v = (first + k) * step;
    if (v > hi + 1e-9 * step) break;
    out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return out;
}

/// Decimals a tick label needs for `step`.
int decimals_for(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

/// Rough width of a label in pixels (sans-serif, ~0.6 em per character).
double text_width_px(const std::string& text, double font_px) {
  size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;  // count UTF-8 code points
  return 0.6 * font_px * static_cast<double>(chars);
}

bool finite_point(const Point& p) { return std::isfinite(p.x_m) && std::isfinite(p.z_m); }

class Svg {
 public:
  Svg(double width_px, double height_px) {
    out_ += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_px, 0) + "\" height=\"" +
            num(height_px, 0) + "\" viewBox=\"0 0 " + num(width_px, 0) + " " + num(height_px, 0) + "\" font-family=\"" +
            kFont + "\" font-size=\"12\">\n";
    out_ += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + num(width_px, 0) + "\" height=\"" +
            num(height_px, 0) + "\" fill=\"#ffffff\"/>\n";
  }
  Svg& raw(const std::string& s) {
    out_ += s;
    return *this;
  }
  void open_group(const std::string& attributes) { out_ += "<g " + attributes + ">\n"; }
  void close_group() { out_ += "</g>\n"; }
  void line(double x1, double y1, double x2, double y2, const std::string& attributes) {
    out_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) + "\" " +
            attributes + "/>\n";
  }
  void text(double x, double y, const std::string& content, const std::string& attributes = "") {
    out_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\"" + (attributes.empty() ? "" : " " + attributes) + ">" +
            xml_escape(content) + "</text>\n";
  }
  /// Text whose content is already markup (e.g. a tspan); the caller escapes.
  void text_markup(double x, double y, const std::string& markup, const std::string& attributes) {
    out_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" " + attributes + ">" + markup + "</text>\n";
  }
  void circle(double cx, double cy, double r, const std::string& attributes) {
    out_ += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\" " + attributes + "/>\n";
  }
  void polyline(const std::vector<std::pair<double, double>>& pts, const std::string& attributes) {
    out_ += "<polyline points=\"";
    for (size_t i = 0; i < pts.size(); ++i) {
      if (i) out_ += ' ';
      out_ += num(pts[i].first) + "," + num(pts[i].second);
    }
    out_ += "\" " + attributes + "/>\n";
  }
  std::string finish() {
    out_ += "</svg>\n";
    return std::move(out_);
  }

 private:
  std::string out_;
};

/// A diamond centred on (x, y) with half-diagonal h.
std::string diamond(double x, double y, double h, const std::string& attributes) {
  return "<polygon points=\"" + num(x) + "," + num(y - h) + " " + num(x + h) + "," + num(y) + " " + num(x) + "," +
         num(y + h) + " " + num(x - h) + "," + num(y) + "\" " + attributes + "/>\n";
}

// Marker styles, shared by the plot and the legend so they always agree. Each reads on both the
// dark and the bright end of viridis and on the white legend strip.
const std::string kSensorInitialHalo = "fill=\"none\" stroke=\"#000000\" stroke-opacity=\"0.6\" stroke-width=\"3.6\"";
const std::string kSensorInitial = "fill=\"none\" stroke=\"#ffffff\" stroke-width=\"1.6\"";
const std::string kSensorFinal = "fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.5\"";
const std::string kWaypoint = "fill=\"#9be3ff\" stroke=\"#10303c\" stroke-width=\"0.8\"";
const std::string kPathHalo =
    "fill=\"none\" stroke=\"#000000\" stroke-opacity=\"0.45\" stroke-width=\"4.5\" "
    "stroke-linejoin=\"round\"";
const std::string kPath = "fill=\"none\" stroke=\"#ff7f0e\" stroke-width=\"2\" stroke-linejoin=\"round\"";
const std::string kSensing = "fill=\"#ff00ff\" stroke=\"#ffffff\" stroke-width=\"1\"";
// A white rim vanishes on the white legend strip: the legend's swatch gets a dark one.
const std::string kSensingLegend = "fill=\"#ff00ff\" stroke=\"#5a005a\" stroke-width=\"1\"";
constexpr double kSensorRadiusPx = 6.0;
constexpr double kSensingRadiusPx = 4.0;
constexpr double kWaypointHalfPx = 4.0;

void draw_variance_map(Svg& svg, const ColumnFrame& f, const WaterColumn& column, const PosteriorError& posterior,
                       const PosteriorMap& map, double amplitude) {
  const Grid& grid = posterior.grid();
  const auto& xs = grid.xs();
  const auto& zs = grid.zs();
  const size_t nz = grid.nz();
  auto level = [&](double v) {
    const double t = amplitude > 0.0 ? v / amplitude : 0.0;
    return std::clamp(static_cast<int>(std::floor(t * kColourLevels)), 0, kColourLevels - 1);
  };
  std::vector<std::string> colours(kColourLevels);
  for (int l = 0; l < kColourLevels; ++l) colours[l] = hex(viridis((l + 0.5) / kColourLevels));

  // One rect per run of equal colour down each grid column; cell (ix, iz) covers
  // [x, x + g) x [z, z + g), clipped to the column.
  svg.open_group("class=\"variance-map\" shape-rendering=\"crispEdges\"");
  for (size_t ix = 0; ix < grid.nx(); ++ix) {
    const double x0 = f.x_px(xs[ix]);
    const double x1 = f.x_px(std::min(xs[ix] + column.grid_m, column.x_max_m));
    size_t iz = 0;
    while (iz < nz) {
      const int l = level(map.variance[ix * nz + iz]);
      size_t end = iz + 1;
      while (end < nz && level(map.variance[ix * nz + end]) == l) ++end;
      const double y0 = f.y_px(zs[iz]);
      const double y1 = f.y_px(end < nz ? zs[end] : column.depth_m);
      svg.raw("<rect x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(x1 - x0) + "\" height=\"" +
              num(y1 - y0) + "\" fill=\"" + colours[static_cast<size_t>(l)] + "\"/>\n");
      iz = end;
    }
  }
  svg.close_group();
}

void draw_column_axes(Svg& svg, const ColumnFrame& f) {
  const double right = f.left_px + f.width_px;
  const double bottom = f.top_px + f.height_px;
  svg.open_group("class=\"axes\" stroke=\"#222222\" fill=\"none\"");
  svg.raw("<rect class=\"frame\" x=\"" + num(f.left_px) + "\" y=\"" + num(f.top_px) + "\" width=\"" + num(f.width_px) +
          "\" height=\"" + num(f.height_px) + "\" stroke-width=\"1\"/>\n");
  const double x_step = nice_step(f.x_max_m - f.x_min_m, 10);
  for (double x : ticks_in(f.x_min_m, f.x_max_m, x_step)) svg.line(f.x_px(x), bottom, f.x_px(x), bottom + 5, "");
  const double z_step = nice_step(f.depth_m, 6);
  for (double z : ticks_in(0.0, f.depth_m, z_step)) svg.line(f.left_px - 5, f.y_px(z), f.left_px, f.y_px(z), "");
  svg.close_group();

  svg.open_group("class=\"tick-labels\" fill=\"#222222\"");
  for (double x : ticks_in(f.x_min_m, f.x_max_m, x_step))
    svg.text(f.x_px(x), bottom + 18, num(x, decimals_for(x_step)), "text-anchor=\"middle\"");
  for (double z : ticks_in(0.0, f.depth_m, z_step))
    svg.text(f.left_px - 8, f.y_px(z) + 4, num(z, decimals_for(z_step)), "text-anchor=\"end\"");
  svg.close_group();

  svg.text(f.left_px + f.width_px / 2, bottom + 38, "x (m)",
           "class=\"axis-label\" text-anchor=\"middle\" font-size=\"13\"");
  const double ly = f.top_px + f.height_px / 2;
  svg.text(f.left_px - 46, ly, "depth (m)",
           "class=\"axis-label\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 " +
               num(f.left_px - 46) + " " + num(ly) + ")\"");

  // The surface, drawn over the map's top edge so "up" is unmistakable.
  svg.line(f.left_px, f.y_px(0.0), right, f.y_px(0.0), "class=\"surface\" stroke=\"#1f6fb4\" stroke-width=\"2.5\"");
  svg.text(right, f.top_px - 6, "surface (z = 0)",
           "class=\"surface-label\" text-anchor=\"end\" fill=\"#1f6fb4\" font-size=\"11\"");
}

void draw_colour_bar(Svg& svg, const ColumnFrame& f, double amplitude) {
  const double x = f.left_px + f.width_px + 22;
  const double w = 16;
  const double top = f.top_px;
  const double h = f.height_px;
  // A vertical gradient, A at the top and 0 at the bottom.
  svg.raw("<defs><linearGradient id=\"variance-gradient\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">");
  for (int i = 0; i <= 8; ++i) {
    const double t = i / 8.0;
    svg.raw("<stop offset=\"" + num(t, 3) + "\" stop-color=\"" + hex(viridis(t)) + "\"/>");
  }
  svg.raw("</linearGradient></defs>\n");
  svg.open_group("class=\"colour-bar\"");
  svg.raw("<rect x=\"" + num(x) + "\" y=\"" + num(top) + "\" width=\"" + num(w) + "\" height=\"" + num(h) +
          "\" fill=\"url(#variance-gradient)\" stroke=\"#222222\" stroke-width=\"1\"/>\n");
  const double a = amplitude > 0.0 ? amplitude : 1.0;
  const double step = nice_step(a, 5);
  for (double v : ticks_in(0.0, a, step)) {
    const double y = top + h * (1.0 - v / a);
    svg.line(x + w, y, x + w + 4, y, "stroke=\"#222222\"");
    svg.text(x + w + 7, y + 4, fixed(v, decimals_for(step)), "fill=\"#222222\"");
  }
  const double lx = x + w + 52;
  const double ly = top + h / 2;
  svg.text(lx, ly, "posterior variance",
           "class=\"axis-label\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 " + num(lx) + " " +
               num(ly) + ")\"");
  svg.close_group();
}

void draw_legend(Svg& svg, const RunRecord& run, double x, double y) {
  struct Item {
    std::string label;
    std::string symbol;  // markup centred on (0, 0)
  };
  std::vector<Item> items;
  if (!run.sensors_initial.empty())
    items.push_back({"initial sensor", "<circle cx=\"0\" cy=\"0\" r=\"6\" " + kSensorInitialHalo +
                                           "/><circle cx=\"0\" cy=\"0\" r=\"6\" " + kSensorInitial + "/>"});
  if (!run.sensors.empty())
    items.push_back({"final sensor", "<circle cx=\"0\" cy=\"0\" r=\"6\" " + kSensorFinal + "/>"});
  if (!run.waypoints_initial.empty()) items.push_back({"initial waypoint", diamond(0, 0, kWaypointHalfPx, kWaypoint)});
  if (run.robot_path.size() >= 2)
    items.push_back({"robot path", "<line x1=\"-10\" y1=\"0\" x2=\"10\" y2=\"0\" " + kPathHalo +
                                       "/><line x1=\"-10\" y1=\"0\" x2=\"10\" y2=\"0\" " + kPath + "/>"});
  if (!run.sensing_points.empty())
    items.push_back({"sensing point", "<circle cx=\"0\" cy=\"0\" r=\"4\" " + kSensingLegend + "/>"});
  svg.open_group("class=\"legend\"");
  double cx = x;
  for (const Item& item : items) {
    svg.raw("<g transform=\"translate(" + num(cx + 10) + " " + num(y) + ")\">" + item.symbol + "</g>\n");
    svg.text(cx + 24, y + 4, item.label, "fill=\"#222222\"");
    cx += 24 + text_width_px(item.label, 12) + 26;
  }
  svg.close_group();
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids most control characters; drop them rather than emit an invalid file.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') break;
        out += c;
    }
  }
  return out;
}

ColumnFrame column_frame(const WaterColumn& column) {
  if (!(column.x_max_m > column.x_min_m) || !(column.depth_m > 0.0) || !(column.grid_m > 0.0))
    throw std::invalid_argument("column_frame: the column needs x_max_m > x_min_m, depth_m > 0 and grid_m > 0 (x " +
                                num(column.x_min_m) + ".." + num(column.x_max_m) + ", depth " + num(column.depth_m) +
                                ", grid " + num(column.grid_m) + ")");
  ColumnFrame f;
  f.left_px = kLayoutLeftPx;
  f.top_px = kLayoutTopPx;
  f.width_px = kLayoutWidthPx - kLayoutLeftPx - kLayoutRightPx;
  // True aspect where it fits; shallow wide columns are stretched vertically so depth stays
  // readable.
  const double span_m = column.x_max_m - column.x_min_m;
  f.height_px = std::clamp(f.width_px * column.depth_m / span_m, kMinPlotHeightPx, kMaxPlotHeightPx);
  f.x_min_m = column.x_min_m;
  f.x_max_m = column.x_max_m;
  f.depth_m = column.depth_m;
  return f;
}

std::string layout_svg(const RunRecord& run, const WaterColumn& column, const CovarianceModel& covariance) {
  const ColumnFrame f = column_frame(column);
  const double height_px = kLayoutTopPx + f.height_px + kLayoutBottomPx;
  Svg svg(kLayoutWidthPx, height_px);

  std::string title = run.algorithm.empty() ? "run" : run.algorithm;
  title += ": posterior error " + fixed(run.posterior_final, 3) + " (initial " + fixed(run.posterior_initial, 3) +
           "), robot path " + fixed(run.path_length_m, 1) + " m";
  if (run.status != "ok") title += " [" + run.status + "]";
  svg.text(f.left_px, 26, title, "class=\"title\" font-size=\"15\" font-weight=\"bold\" fill=\"#111111\"");
  svg.text(f.left_px, 44,
           "posterior error without the robot " + fixed(run.posterior_final_without_robot, 3) +
               "; colour: posterior variance of the final layout (sensors + sensing points); depth axis "
               "×" +
               num(f.height_px / f.width_px * (column.x_max_m - column.x_min_m) / column.depth_m, 1),
           "class=\"subtitle\" font-size=\"11\" fill=\"#555555\"");

  std::vector<Point> final_points;
  for (const Point& p : run.sensors)
    if (finite_point(p)) final_points.push_back(p);
  for (const Point& p : run.sensing_points)
    if (finite_point(p)) final_points.push_back(p);
  const PosteriorError posterior(column, covariance);
  const PosteriorMap map = posterior.map(final_points);
  draw_variance_map(svg, f, column, posterior, map, covariance.amplitude());
  draw_column_axes(svg, f);
  draw_colour_bar(svg, f, covariance.amplitude());

  svg.open_group("class=\"data\"");
  // How far each sensor moved: a faint dashed line from its initial to its final position.
  if (run.sensors_initial.size() == run.sensors.size()) {
    svg.open_group(
        "class=\"sensor-moves\" stroke=\"#ffffff\" stroke-opacity=\"0.75\" stroke-dasharray=\"3 "
        "3\"");
    for (size_t i = 0; i < run.sensors.size(); ++i) {
      const Point& a = run.sensors_initial[i];
      const Point& b = run.sensors[i];
      if (finite_point(a) && finite_point(b) && distance_m(a, b) > 1e-6)
        svg.line(f.x_px(a.x_m), f.y_px(a.z_m), f.x_px(b.x_m), f.y_px(b.z_m), "");
    }
    svg.close_group();
  }
  svg.open_group("class=\"waypoints-initial\"");
  for (const Point& p : run.waypoints_initial)
    if (finite_point(p))
      svg.raw(diamond(f.x_px(p.x_m), f.y_px(p.z_m), kWaypointHalfPx, "class=\"waypoint-initial\" " + kWaypoint));
  svg.close_group();

  if (run.robot_path.size() >= 2) {
    std::vector<std::pair<double, double>> pts;
    for (const Point& p : run.robot_path)
      if (finite_point(p)) pts.emplace_back(f.x_px(p.x_m), f.y_px(p.z_m));
    svg.polyline(pts, "class=\"robot-path-halo\" " + kPathHalo);
    svg.polyline(pts, "class=\"robot-path\" " + kPath);
  }

  svg.open_group("class=\"sensors-initial\"");
  for (const Point& p : run.sensors_initial) {
    if (!finite_point(p)) continue;
    svg.circle(f.x_px(p.x_m), f.y_px(p.z_m), kSensorRadiusPx, "class=\"sensor-initial-halo\" " + kSensorInitialHalo);
    svg.circle(f.x_px(p.x_m), f.y_px(p.z_m), kSensorRadiusPx, "class=\"sensor-initial\" " + kSensorInitial);
  }
  svg.close_group();

  svg.open_group("class=\"sensing-points\"");
  for (const Point& p : run.sensing_points)
    if (finite_point(p))
      svg.circle(f.x_px(p.x_m), f.y_px(p.z_m), kSensingRadiusPx, "class=\"sensing-point\" " + kSensing);
  svg.close_group();

  svg.open_group("class=\"sensors-final\"");
  for (size_t i = 0; i < run.sensors.size(); ++i) {
    const Point& p = run.sensors[i];
    if (!finite_point(p)) continue;
    const int id = i < run.sensor_ids.size() ? run.sensor_ids[i] : static_cast<int>(i + 1);
    svg.circle(f.x_px(p.x_m), f.y_px(p.z_m), kSensorRadiusPx,
               "class=\"sensor-final\" data-id=\"" + std::to_string(id) + "\" " + kSensorFinal);
  }
  svg.close_group();

  // Sensor ids beside the final markers, white on a dark halo so they read on any colour.
  svg.open_group(
      "class=\"sensor-ids\" font-size=\"10\" font-weight=\"bold\" fill=\"#ffffff\" "
      "stroke=\"#000000\" "
      "stroke-width=\"2.5\" stroke-opacity=\"0.8\" paint-order=\"stroke\"");
  for (size_t i = 0; i < run.sensors.size(); ++i) {
    const Point& p = run.sensors[i];
    if (!finite_point(p)) continue;
    const int id = i < run.sensor_ids.size() ? run.sensor_ids[i] : static_cast<int>(i + 1);
    // Right of the marker, clear of the vertical move line; left of it at the right edge.
    const bool at_right_edge = p.x_m > column.x_max_m - 0.05 * (column.x_max_m - column.x_min_m);
    svg.text(f.x_px(p.x_m) + (at_right_edge ? -9.0 : 9.0), f.y_px(p.z_m) + 4, std::to_string(id),
             at_right_edge ? "text-anchor=\"end\"" : "");
  }
  svg.close_group();
  svg.close_group();  // data

  draw_legend(svg, run, f.left_px, f.top_px + f.height_px + 66);
  return svg.finish();
}

namespace {

struct Panel {
  double left_px, top_px, width_px, height_px;
  double x_lo, x_hi, y_lo, y_hi;
  double x_px(double x) const { return left_px + (x - x_lo) / (x_hi - x_lo) * width_px; }
  double y_px(double y) const { return top_px + (1.0 - (y - y_lo) / (y_hi - y_lo)) * height_px; }
};

/// A y range that starts and ends on ticks and never collapses to a point.
std::pair<double, double> nice_range(double lo, double hi, double* step) {
  if (!(hi - lo > 1e-12 * std::max(1.0, std::abs(hi)))) {
    const double pad = std::max(1e-3, 0.05 * std::abs(hi));
    lo -= pad;
    hi += pad;
  }
  *step = nice_step(hi - lo, 4);
  return {std::floor(lo / *step + 1e-9) * *step, std::ceil(hi / *step - 1e-9) * *step};
}

void draw_panel(Svg& svg, const Panel& p, double y_step, double x_step, bool x_labels,
                const std::string& y_label_markup, const std::vector<std::pair<double, double>>& data,
                const std::string& series_class, const std::string& colour) {
  const double bottom = p.top_px + p.height_px;
  svg.open_group("class=\"panel " + series_class + "-panel\"");
  svg.open_group("class=\"grid\" stroke=\"#e4e4e4\" stroke-width=\"1\"");
  for (double y : ticks_in(p.y_lo, p.y_hi, y_step))
    svg.line(p.left_px, p.y_px(y), p.left_px + p.width_px, p.y_px(y), "");
  svg.close_group();
  svg.open_group("class=\"axes\" stroke=\"#222222\" fill=\"none\"");
  svg.raw("<rect class=\"frame\" x=\"" + num(p.left_px) + "\" y=\"" + num(p.top_px) + "\" width=\"" + num(p.width_px) +
          "\" height=\"" + num(p.height_px) + "\"/>\n");
  for (double x : ticks_in(p.x_lo, p.x_hi, x_step)) svg.line(p.x_px(x), bottom, p.x_px(x), bottom + 5, "");
  for (double y : ticks_in(p.y_lo, p.y_hi, y_step)) svg.line(p.left_px - 5, p.y_px(y), p.left_px, p.y_px(y), "");
  svg.close_group();
  svg.open_group("class=\"tick-labels\" fill=\"#222222\"");
  if (x_labels)
    for (double x : ticks_in(p.x_lo, p.x_hi, x_step))
      svg.text(p.x_px(x), bottom + 18, num(x, decimals_for(x_step)), "text-anchor=\"middle\"");
  for (double y : ticks_in(p.y_lo, p.y_hi, y_step))
    svg.text(p.left_px - 8, p.y_px(y) + 4, fixed(y, decimals_for(y_step)), "text-anchor=\"end\"");
  svg.close_group();
  const double lx = p.left_px - 62;
  const double ly = p.top_px + p.height_px / 2;
  svg.text_markup(lx, ly, y_label_markup,
                  "class=\"axis-label\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 " + num(lx) +
                      " " + num(ly) + ")\"");

  std::vector<std::pair<double, double>> pts;
  for (const auto& d : data) pts.emplace_back(p.x_px(d.first), p.y_px(d.second));
  svg.polyline(pts, "class=\"series " + series_class + "\" fill=\"none\" stroke=\"" + colour +
                        "\" stroke-width=\"2\" stroke-linejoin=\"round\"");
  if (pts.size() <= 60) {  // markers while they stay distinct
    svg.open_group("class=\"" + series_class + "-markers\" fill=\"" + colour + "\"");
    for (const auto& q : pts) svg.circle(q.first, q.second, 3, "");
    svg.close_group();
  }
  svg.close_group();
}

}  // namespace

std::string history_svg(const RunRecord& run) {
  const auto& h = run.history;
  if (h.size() < 2) return "";
  constexpr double kWidth = 760, kLeft = 90, kRight = 30, kTop = 52, kPanelH = 190, kGap = 28, kBottom = 50;
  const double height = kTop + 2 * kPanelH + kGap + kBottom;
  Svg svg(kWidth, height);

  std::vector<std::pair<double, double>> objective, posterior;
  double it_lo = h.front().iteration, it_hi = h.front().iteration;
  double o_lo = h.front().objective, o_hi = o_lo, p_lo = h.front().posterior, p_hi = p_lo;
  for (const IterationRecord& r : h) {
    if (!std::isfinite(r.objective) || !std::isfinite(r.posterior)) continue;
    objective.emplace_back(r.iteration, r.objective);
    posterior.emplace_back(r.iteration, r.posterior);
    it_lo = std::min<double>(it_lo, r.iteration);
    it_hi = std::max<double>(it_hi, r.iteration);
    o_lo = std::min(o_lo, r.objective);
    o_hi = std::max(o_hi, r.objective);
    p_lo = std::min(p_lo, r.posterior);
    p_hi = std::max(p_hi, r.posterior);
  }
  if (!(it_hi > it_lo)) it_hi = it_lo + 1;
  const double x_step = std::max(1.0, nice_step(it_hi - it_lo, 10));

  std::string title =
      (run.algorithm.empty() ? std::string("run") : run.algorithm) + ": objective and posterior error per iteration";
  svg.text(kLeft, 26, title, "class=\"title\" font-size=\"15\" font-weight=\"bold\" fill=\"#111111\"");
  svg.text(kLeft, 43,
           "objective " + fixed(run.objective_initial, 4) + " → " + fixed(run.objective_final, 4) +
               ", posterior error " + fixed(run.posterior_initial, 4) + " → " + fixed(run.posterior_final, 4) + ", " +
               std::to_string(run.iterations) + " iterations" + (run.converged ? ", converged" : ", not converged"),
           "class=\"subtitle\" font-size=\"11\" fill=\"#555555\"");

  double o_step = 1, p_step = 1;
  const auto o_range = nice_range(o_lo, o_hi, &o_step);
  const auto p_range = nice_range(p_lo, p_hi, &p_step);
  const double pw = kWidth - kLeft - kRight;
  const Panel top{kLeft, kTop, pw, kPanelH, it_lo, it_hi, o_range.first, o_range.second};
  const Panel low{kLeft, kTop + kPanelH + kGap, pw, kPanelH, it_lo, it_hi, p_range.first, p_range.second};
  draw_panel(svg, top, o_step, x_step, false, "objective H<tspan baseline-shift=\"super\" font-size=\"9\">R</tspan>",
             objective, "series-objective", "#1f77b4");
  draw_panel(svg, low, p_step, x_step, true, "posterior error", posterior, "series-posterior", "#d62728");
  svg.text(kLeft + pw / 2, low.top_px + kPanelH + 40, "iteration",
           "class=\"axis-label\" text-anchor=\"middle\" font-size=\"13\"");
  return svg.finish();
}

}  // namespace aquapath::core
