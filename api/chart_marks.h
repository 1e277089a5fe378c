// Internal to the cost-error chart's SVG: the marks of the variants. The failed ones in a band
// above the plot, the plotted ones as circles (ringed on the Pareto front, a diamond on the
// stability boundary), the front as a step line, one label per place; and the shapes and colours
// the legend repeats. Not an API.
#pragma once
#include <cstddef>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "chart_axes.h"
#include "chart_page.h"
#include "study_chart_detail.h"

namespace talus::api::chart_detail {

// The failed variants (indices into `failed`) flowed into rows `width` px wide.
std::vector<std::vector<std::size_t>> band_rows(const json& failed, double width);

// The band of failed variants (l.band_rows) between the title and the plot; none without them.
void write_failed_band(std::ostringstream& s, const json& chart, const Layout& l);

// A plotted point and its place on the page [px].
struct Placed {
  const json* point;
  double cx, cy;
};

std::vector<Placed> place(const json& points, const Axes& a);

void write_front(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed, const Layout& l);
void write_points(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed);
void write_labels(std::ostringstream& s, const std::vector<Placed>& placed, const Layout& l);

// The axes' colours, in the order the axes appear among the points (the reference grey).
std::map<std::string, std::string> axis_colours(const json& points);

// An "x" of half-size r at (x, y).
void write_cross(std::ostringstream& s, double x, double y, double r, const char* cls, const char* colour);

// A diamond of half-size r around (x, y): the stability-boundary marker.
void write_diamond(std::ostringstream& s, double x, double y, double r, const char* cls);

}  // namespace talus::api::chart_detail
