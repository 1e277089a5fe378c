// Internal to the cost-error chart's SVG: its two log axes. The ranges (whole decades around the
// points, the y axis starting just under the floor of exact points), the pixel mapping, and the
// drawing: frame, decade ticks and grid, minor ticks, the floor line, the axis titles. Not an API.
#pragma once
#include <cmath>
#include <sstream>

#include "chart_page.h"
#include "study_chart_detail.h"

namespace talus::api::chart_detail {

// A log10 axis: [lo, hi] in decades onto pixels [p0, p1].
struct LogAxis {
  double lo = 0, hi = 1, p0 = 0, p1 = 1;
  double operator()(double v) const { return at_decade(v > 0 && std::isfinite(v) ? std::log10(v) : lo); }
  double at_decade(double d) const { return p0 + (d - lo) / (hi - lo) * (p1 - p0); }
};

struct Axes {
  LogAxis x, y;
  bool floor_shown = false;
  double floor = kEmptyFloor;
};

// The axes of a chart's points (x their cost, y their y_plot) onto the plot of `l`.
Axes axes_of(const json& chart, const Layout& l);

// The frame, the ticks and grid of both axes, the floor line and the axis titles (and "no variant
// to plot" over an empty plot).
void write_axes(std::ostringstream& s, const json& chart, const Axes& a, const Layout& l);

}  // namespace talus::api::chart_detail
