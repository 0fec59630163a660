// canlog/svg_plot.cpp — the SVG writer.
#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../xml_text.hpp"

namespace slicegrasp {
namespace canlog {
namespace {

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string tick_label(double v, double step) {
  char b[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(b, sizeof b, "%.*f", decimals, std::fabs(v) < step * 1e-6 ? 0.0 : v);
  return b;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || target < 1) return t;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) t.push_back(v);
  return t;
}

std::string render_svg(const Figure& fig) {
  const int ml = 80, mr = 190, mt = 40, mb = 50, gap = 40;
  const int np = static_cast<int>(fig.panels.size());
  const int H = mt + np * fig.panel_height + (np > 0 ? (np - 1) * gap : 0) + mb;
  const int pw = fig.width - ml - mr;
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const Panel& p : fig.panels)
    for (const Series& s : p.series)
      for (const auto& [t, y] : s.points)
        if (std::isfinite(t) && std::isfinite(y)) {
          t0 = std::min(t0, t);
          t1 = std::max(t1, t);
        }
  if (!(t1 > t0)) {
    if (std::isfinite(t0)) t1 = t0 + 1;
    else t0 = 0, t1 = 1;
  }
  std::string o;
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(fig.width) + "\" height=\"" +
       std::to_string(H) + "\" viewBox=\"0 0 " + std::to_string(fig.width) + " " + std::to_string(H) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<text x=\"" + num(fig.width / 2.0) + "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" + xml_escape(fig.title) +
       "</text>\n";
  const std::vector<double> xt = nice_ticks(0, t1 - t0, 10);
  for (int pi = 0; pi < np; ++pi) {
    const Panel& p = fig.panels[static_cast<std::size_t>(pi)];
    const int top = mt + pi * (fig.panel_height + gap), bottom = top + fig.panel_height;
    double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
    for (const Series& s : p.series)
      for (const auto& [t, y] : s.points)
        if (std::isfinite(t) && std::isfinite(y)) {
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
        }
    if (!std::isfinite(y0)) y0 = 0, y1 = 1;
    if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
    const double pad = (y1 - y0) * 0.05;
    y0 -= pad;
    y1 += pad;
    auto X = [&](double t) { return ml + (t - t0) / (t1 - t0) * pw; };
    auto Y = [&](double y) { return bottom - (y - y0) / (y1 - y0) * fig.panel_height; };
    // frame, grid, ticks
    o += "<rect x=\"" + std::to_string(ml) + "\" y=\"" + std::to_string(top) + "\" width=\"" + std::to_string(pw) +
         "\" height=\"" + std::to_string(fig.panel_height) + "\" fill=\"none\" stroke=\"black\"/>\n";
    const std::vector<double> yt = nice_ticks(y0, y1, 6);
    const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
    for (double v : yt) {
      o += "<line x1=\"" + std::to_string(ml) + "\" x2=\"" + std::to_string(ml + pw) + "\" y1=\"" + num(Y(v)) +
           "\" y2=\"" + num(Y(v)) + "\" stroke=\"#ddd\"/>\n";
      o += "<text x=\"" + std::to_string(ml - 6) + "\" y=\"" + num(Y(v) + 4) + "\" text-anchor=\"end\">" +
           tick_label(v, ystep) + "</text>\n";
    }
    const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
    for (double v : xt) {
      o += "<line x1=\"" + num(X(t0 + v)) + "\" x2=\"" + num(X(t0 + v)) + "\" y1=\"" + std::to_string(top) +
           "\" y2=\"" + std::to_string(bottom) + "\" stroke=\"#eee\"/>\n";
      o += "<text x=\"" + num(X(t0 + v)) + "\" y=\"" + std::to_string(bottom + 16) + "\" text-anchor=\"middle\">" +
           tick_label(v, xstep) + "</text>\n";
    }
    o += "<text transform=\"translate(" + std::to_string(20) + "," + num((top + bottom) / 2.0) +
         ") rotate(-90)\" text-anchor=\"middle\">" + xml_escape(p.y_label) + "</text>\n";
    if (pi == np - 1)
      o += "<text x=\"" + num(ml + pw / 2.0) + "\" y=\"" + std::to_string(bottom + 38) + "\" text-anchor=\"middle\">" +
           xml_escape(fig.x_label) + "</text>\n";
    // series, reduced to the min/max envelope per pixel column
    for (std::size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      const char* colour = kPalette[si % (sizeof kPalette / sizeof kPalette[0])];
      std::string pts;
      int col = -1;
      double cmin = 0, cmax = 0, cmin_t = 0, cmax_t = 0;
      auto emit = [&]() {
        if (col < 0) return;
        const bool min_first = cmin_t <= cmax_t;
        const double a = min_first ? cmin : cmax, at = min_first ? cmin_t : cmax_t;
        const double b = min_first ? cmax : cmin, bt = min_first ? cmax_t : cmin_t;
        pts += num(X(at)) + "," + num(Y(a)) + " ";
        if (b != a) pts += num(X(bt)) + "," + num(Y(b)) + " ";
      };
      for (const auto& [t, y] : s.points) {
        if (!std::isfinite(t) || !std::isfinite(y)) continue;
        const int c = static_cast<int>(X(t));
        if (c != col) {
          emit();
          col = c;
          cmin = cmax = y;
          cmin_t = cmax_t = t;
        } else {
          if (y < cmin) cmin = y, cmin_t = t;
          if (y > cmax) cmax = y, cmax_t = t;
        }
      }
      emit();
      if (!pts.empty())
        o += "<polyline fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"1.2\" points=\"" + pts +
             "\"/>\n";
      const int ly = top + 14 + static_cast<int>(si) * 18;
      o += "<line x1=\"" + std::to_string(ml + pw + 12) + "\" x2=\"" + std::to_string(ml + pw + 36) + "\" y1=\"" +
           std::to_string(ly - 4) + "\" y2=\"" + std::to_string(ly - 4) + "\" stroke=\"" + colour +
           "\" stroke-width=\"2\"/>\n";
      o += "<text x=\"" + std::to_string(ml + pw + 42) + "\" y=\"" + std::to_string(ly) + "\">" + xml_escape(s.name) +
           (s.points.empty() ? " (no data)" : "") + "</text>\n";
    }
  }
  o += "</svg>\n";
  return o;
}

}  // namespace canlog
}  // namespace slicegrasp
