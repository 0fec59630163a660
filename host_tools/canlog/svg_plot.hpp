// canlog/svg_plot.hpp — line charts of time series as a standalone SVG file.
//
// Why it exists: a person tuning the gripper wants to look at joint angles and
// motor current against time without installing a plotting stack; SVG opens
// in any browser. No dependency: the SVG is written here.
//
// A Figure holds panels stacked vertically, sharing the time axis; each panel
// has a y label, and series (name, colour chosen from a fixed palette, points
// (t, y)). render() draws axes with "nice" ticks (1/2/5 x 10^k), tick labels,
// the axis labels, a legend per panel and a title. Series longer than the
// plot's width in pixels are reduced to the min and max of each pixel column
// (the envelope a person would see anyway), so a one-hour 1 kHz log stays a
// small file. Non-finite points are skipped. Host code; not thread-safe.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace slicegrasp {
namespace canlog {

struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;  ///< (t in s, y), t non-decreasing
};

struct Panel {
  std::string y_label;
  std::vector<Series> series;
};

struct Figure {
  std::string title;
  std::string x_label = "time since the first frame, s";
  std::vector<Panel> panels;
  int width = 1000;        ///< px
  int panel_height = 320;  ///< px per panel
};

/// The whole SVG document.
std::string render_svg(const Figure& fig);

/// Tick positions covering [lo, hi] with about `target` ticks (1/2/5 steps).
std::vector<double> nice_ticks(double lo, double hi, int target);

}  // namespace canlog
}  // namespace slicegrasp
