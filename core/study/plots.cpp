#include "core/study/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/io/figures.h"

namespace aquapath::core {

namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                    "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};

std::string num(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return num(std::abs(v) < step * 1e-6 ? 0.0 : v, decimals);
}

/// A range that holds [lo, hi] with about `target` ticks at round steps.
std::pair<double, double> nice(double lo, double hi, int target, double* step) {
  if (!(hi > lo)) {
    const double pad = std::max(std::abs(lo) * 0.05, 1e-3);
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  *step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
  return {std::floor(lo / *step) * *step, std::ceil(hi / *step) * *step};
}

/// The plot area and its axes.
struct PlotFrame {
  double left = 70, top = 40, width = 520, height = 260;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double py(double y) const { return top + height - (y - y0) / (y1 - y0) * height; }
};

void axes(std::ostringstream& out, const PlotFrame& f, double x_step, double y_step, bool x_ticks) {
  out << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\"" << f.width << "\" height=\"" << f.height
      << "\" fill=\"none\" stroke=\"#444\"/>\n";
  for (double y = f.y0; y <= f.y1 + y_step * 1e-6; y += y_step) {
    out << "<line x1=\"" << f.left << "\" x2=\"" << f.left + f.width << "\" y1=\"" << num(f.py(y)) << "\" y2=\""
        << num(f.py(y)) << "\" stroke=\"#ddd\"/>\n";
    out << "<text x=\"" << f.left - 6 << "\" y=\"" << num(f.py(y) + 4) << "\" text-anchor=\"end\" font-size=\"11\">"
        << label(y, y_step) << "</text>\n";
  }
  if (!x_ticks) return;
  for (double x = f.x0; x <= f.x1 + x_step * 1e-6; x += x_step) {
    out << "<text x=\"" << num(f.px(x)) << "\" y=\"" << f.top + f.height + 16
        << "\" text-anchor=\"middle\" font-size=\"11\">" << label(x, x_step) << "</text>\n";
  }
}

std::string header(double w, double h, const std::string& title) {
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << w << "\" height=\"" << h
      << "\" viewBox=\"0 0 " << w << " " << h << "\" font-family=\"sans-serif\">\n<title>" << xml_escape(title)
      << "</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << w / 2
      << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << xml_escape(title) << "</text>\n";
  return out.str();
}

}  // namespace

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series) {
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      const double lo = i < s.lo.size() && std::isfinite(s.lo[i]) ? s.lo[i] : s.y[i];
      const double hi = i < s.hi.size() && std::isfinite(s.hi[i]) ? s.hi[i] : s.y[i];
      ylo = std::min({ylo, s.y[i], lo});
      yhi = std::max({yhi, s.y[i], hi});
    }
  }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  PlotFrame f;
  double xs = 1, ys = 1;
  std::tie(f.x0, f.x1) = nice(xlo, xhi, 8, &xs);
  std::tie(f.y0, f.y1) = nice(ylo, yhi, 6, &ys);
  const double legend_h = 18.0 * static_cast<double>(series.size());
  const double w = 800, h = std::max(360.0, f.top + f.height + 50 + 10);
  std::ostringstream out;
  out << header(w, h, title);
  axes(out, f, xs, ys, true);
  out << "<text x=\"" << f.left + f.width / 2 << "\" y=\"" << f.top + f.height + 36
      << "\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(x_label) << "</text>\n";
  out << "<text transform=\"translate(16," << f.top + f.height / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(y_label) << "</text>\n";
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const std::string colour = kColours[k % std::size(kColours)];
    std::string points;
    out << "<g class=\"series\" data-name=\"" << xml_escape(s.name) << "\">\n";
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      points += num(f.px(s.x[i])) + "," + num(f.py(s.y[i])) + " ";
      if (i < s.lo.size() && i < s.hi.size() && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i])) {
        out << "<line x1=\"" << num(f.px(s.x[i])) << "\" x2=\"" << num(f.px(s.x[i])) << "\" y1=\"" << num(f.py(s.lo[i]))
            << "\" y2=\"" << num(f.py(s.hi[i])) << "\" stroke=\"" << colour << "\" stroke-opacity=\"0.6\"/>\n";
      }
      out << "<circle cx=\"" << num(f.px(s.x[i])) << "\" cy=\"" << num(f.py(s.y[i])) << "\" r=\"2.5\" fill=\"" << colour
          << "\"/>\n";
    }
    out << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\""
        << (s.dashed ? " stroke-dasharray=\"5,3\"" : "") << "/>\n</g>\n";
    const double ly = f.top + 6 + 18.0 * static_cast<double>(k);
    const double lx = f.left + f.width + 14;
    out << "<line x1=\"" << lx << "\" x2=\"" << lx + 20 << "\" y1=\"" << ly << "\" y2=\"" << ly << "\" stroke=\""
        << colour << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "") << "/>\n";
    out << "<text x=\"" << lx + 26 << "\" y=\"" << ly + 4 << "\" font-size=\"11\">" << xml_escape(s.name)
        << "</text>\n";
  }
  (void)legend_h;
  out << "</svg>\n";
  return out.str();
}

std::string box_plot_svg(const std::string& title, const std::string& y_label, const std::vector<Box>& boxes) {
  double ylo = INFINITY, yhi = -INFINITY;
  for (const Box& b : boxes) {
    if (!std::isfinite(b.min) || !std::isfinite(b.max)) continue;
    ylo = std::min(ylo, b.min);
    yhi = std::max(yhi, b.max);
  }
  if (!std::isfinite(ylo)) ylo = 0, yhi = 1;
  PlotFrame f;
  f.width = std::max(300.0, 70.0 * static_cast<double>(boxes.size()));
  double ys = 1;
  std::tie(f.y0, f.y1) = nice(ylo, yhi, 6, &ys);
  f.x0 = 0;
  f.x1 = static_cast<double>(std::max<size_t>(boxes.size(), 1));
  const double w = f.left + f.width + 80, h = f.top + f.height + 70;  // room for the last slanted label
  std::ostringstream out;
  out << header(w, h, title);
  axes(out, f, 1, ys, false);
  out << "<text transform=\"translate(16," << f.top + f.height / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(y_label) << "</text>\n";
  for (size_t k = 0; k < boxes.size(); ++k) {
    const Box& b = boxes[k];
    const double cx = f.px(static_cast<double>(k) + 0.5), half = std::min(22.0, f.width / f.x1 * 0.3);
    const std::string colour = kColours[k % std::size(kColours)];
    out << "<g class=\"box\" data-name=\"" << xml_escape(b.name) << "\">\n";
    out << "<line x1=\"" << num(cx) << "\" x2=\"" << num(cx) << "\" y1=\"" << num(f.py(b.min)) << "\" y2=\""
        << num(f.py(b.max)) << "\" stroke=\"#444\"/>\n";
    out << "<rect x=\"" << num(cx - half) << "\" y=\"" << num(f.py(b.q3)) << "\" width=\"" << num(2 * half)
        << "\" height=\"" << num(std::max(0.5, f.py(b.q1) - f.py(b.q3))) << "\" fill=\"" << colour
        << "\" fill-opacity=\"0.35\" stroke=\"" << colour << "\"/>\n";
    out << "<line x1=\"" << num(cx - half) << "\" x2=\"" << num(cx + half) << "\" y1=\"" << num(f.py(b.median))
        << "\" y2=\"" << num(f.py(b.median)) << "\" stroke=\"#000\" stroke-width=\"2\"/>\n";
    out << "<circle cx=\"" << num(cx) << "\" cy=\"" << num(f.py(b.mean)) << "\" r=\"3\" fill=\"#000\"/>\n</g>\n";
    out << "<text transform=\"translate(" << num(cx + 4) << "," << f.top + f.height + 12
        << ") rotate(30)\" font-size=\"11\">" << xml_escape(b.name) << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace aquapath::core
