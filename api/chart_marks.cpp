// The marks of the cost-error chart's variants (chart_marks.h).
#include "chart_marks.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "svg.h"

namespace talus::api::chart_detail {

namespace {

constexpr double kLabelCharWidth = 6.1;   // an 11 px label character, roughly
constexpr double kLabelHeight = 12;
constexpr std::size_t kLabelNames = 3;    // names in the label of coincident points

constexpr const char* kReferenceColour = "#555555";
constexpr const char* kAxisColours[] = {"#0072b2", "#009e73", "#d55e00", "#cc79a7",
                                        "#56b4e9", "#e69f00", "#7f3c8d", "#3969ac"};

std::string failed_text(const json& f) { return text(f, "id") + " (" + text(f, "code") + ")"; }

double failed_width(const json& f) { return 22 + kCharWidth * double(failed_text(f).size()) + 14; }

std::string point_tip(const json& p, const json& chart) {
  const std::string y = flag(p, "at_floor") ? "0 (exact)" : format_number(number_or(p, "y", 0));
  std::string tip = text(p, "id") + ": " + text(chart, "cost") + " = " + format_number(number_or(p, "x", 0)) + ", " +
                    text(chart, "metric") + " = " + y;
  if (flag(p, "pareto")) tip += "; on the Pareto front";
  if (text(p, "boundary") == "largest_passing") tip += "; largest passing " + text(p, "axis");
  return tip;
}

// A box on the page [px], for keeping labels apart.
struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// The text of the label of coincident points: their knob values (the largest passing one of a
// boundary axis said so), at most kLabelNames of them.
std::string label_text(const std::vector<const Placed*>& group) {
  std::string label;
  for (std::size_t i = 0; i < group.size() && i < kLabelNames; ++i) {
    const json& p = *group[i]->point;
    label += (i ? ", " : "") + text(p, "value_text");
    if (text(p, "boundary") == "largest_passing") label += " (largest passing)";
  }
  if (group.size() > kLabelNames) label += " +" + std::to_string(group.size() - kLabelNames);
  return label;
}

// The points grouped by place (to the pixel), in the order they come.
std::vector<std::vector<const Placed*>> by_place(const std::vector<Placed>& placed) {
  std::map<std::pair<long, long>, std::size_t> index;
  std::vector<std::vector<const Placed*>> groups;
  for (const Placed& q : placed) {
    const auto [it, fresh] = index.insert({{std::lround(q.cx), std::lround(q.cy)}, groups.size()});
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(&q);
  }
  return groups;
}

// The label's box: right above the point, else right below, left above, left below, whichever
// first stays in the plot and clear of the labels and points already there (else the clearest).
Box label_box(double cx, double cy, double width, const std::vector<Box>& taken, const Layout& l) {
  const double gap = kPointRadius + 3;
  const Box candidates[] = {{cx + gap, cy - gap - kLabelHeight, cx + gap + width, cy - gap},
                            {cx + gap, cy + gap, cx + gap + width, cy + gap + kLabelHeight},
                            {cx - gap - width, cy - gap - kLabelHeight, cx - gap, cy - gap},
                            {cx - gap - width, cy + gap, cx - gap, cy + gap + kLabelHeight}};
  const Box* best = &candidates[0];
  long fewest = -1;
  for (const Box& b : candidates) {
    long clashes = std::count_if(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); });
    if (b.x0 < l.plot_left || b.x1 > l.plot_right || b.y0 < l.plot_top || b.y1 > l.plot_bottom) clashes += 1;
    if (clashes == 0) return b;
    if (fewest < 0 || clashes < fewest) best = &b, fewest = clashes;
  }
  return *best;
}

}  // namespace

// The axes' colours, in the order the axes appear among the points (the reference grey).
std::map<std::string, std::string> axis_colours(const json& points) {
  std::map<std::string, std::string> out;
  std::size_t next = 0;
  for (const json& p : points) {
    const std::string axis = text(p, "axis");
    if (out.count(axis)) continue;
    out[axis] = axis == "reference" ? kReferenceColour : kAxisColours[next++ % std::size(kAxisColours)];
  }
  return out;
}

// The failed variants flowed into rows the width of the plot.
std::vector<std::vector<std::size_t>> band_rows(const json& failed, double width) {
  std::vector<std::vector<std::size_t>> rows;
  double used = width;
  for (std::size_t i = 0; i < failed.size(); ++i) {
    const double w = failed_width(failed[i]);
    if (rows.empty() || used + w > width) {
      rows.emplace_back();
      used = 0;
    }
    rows.back().push_back(i);
    used += w;
  }
  return rows;
}

// An "x" of half-size r at (x, y).
void write_cross(std::ostringstream& s, double x, double y, double r, const char* cls, const char* colour) {
  s << "<path class=\"" << cls << "\" d=\"M " << px(x - r) << " " << px(y - r) << " L " << px(x + r) << " "
    << px(y + r) << " M " << px(x - r) << " " << px(y + r) << " L " << px(x + r) << " " << px(y - r)
    << "\" stroke=\"" << colour << "\" stroke-width=\"2.5\" fill=\"none\"/>";
}

// A diamond of half-size r around (x, y): the stability-boundary marker.
void write_diamond(std::ostringstream& s, double x, double y, double r, const char* cls) {
  s << "<path class=\"" << cls << "\" d=\"M " << px(x) << " " << px(y - r) << " L " << px(x + r) << " " << px(y)
    << " L " << px(x) << " " << px(y + r) << " L " << px(x - r) << " " << px(y) << " Z\" fill=\"none\" stroke=\""
    << kBoundaryColour << "\" stroke-width=\"2\"/>";
}

void write_failed_band(std::ostringstream& s, const json& chart, const Layout& l) {
  if (l.band_rows.empty()) return;
  const json& failed = list(chart, "failed");
  s << "<rect class=\"failed-band\" x=\"" << px(l.plot_left) << "\" y=\"" << px(l.band_top) << "\" width=\""
    << px(l.plot_right - l.plot_left) << "\" height=\"" << px(l.plot_top - kBandGap - l.band_top)
    << "\" fill=\"#fdecea\" stroke=\"#f4b6ae\"/>\n";
  s << "<text x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(l.band_top + kBandPadding + 14)
    << "\" text-anchor=\"end\" fill=\"" << kFailedColour << "\">failed</text>\n";
  for (std::size_t r = 0; r < l.band_rows.size(); ++r) {
    double x = l.plot_left + kBandPadding + 8;
    const double y = l.band_top + kBandPadding + kBandRowHeight * (double(r) + 0.5);
    for (std::size_t i : l.band_rows[r]) {
      const json& f = failed[i];
      const bool on_boundary = !get_or_null(f, "boundary").is_null();
      s << "<g class=\"failed" << (on_boundary ? " boundary" : "") << "\"><title>"
        << xml_escape(text(f, "id") + ": " + text(f, "code") + ": " + text(f, "message")) << "</title>";
      write_cross(s, x, y, 5, "failed-mark", kFailedColour);
      if (on_boundary) write_diamond(s, x, y, 9, "boundary-mark");
      s << "<text x=\"" << px(x + 14) << "\" y=\"" << px(y + 4) << "\">" << xml_escape(failed_text(f))
        << "</text></g>\n";
      x += failed_width(f);
    }
  }
}

std::vector<Placed> place(const json& points, const Axes& a) {
  std::vector<Placed> out;
  for (const json& p : points) out.push_back({&p, a.x(number_or(p, "x", 0)), a.y(number_or(p, "y_plot", 0))});
  return out;
}

// The front as a step line by increasing cost: down from the top of the plot to the cheapest
// point, across and down to each next one, then across to the right edge.
void write_front(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed, const Layout& l) {
  std::vector<const Placed*> front;
  for (const json& id : list(chart, "front"))
    for (const Placed& p : placed)
      if (id.is_string() && text(*p.point, "id") == id.get<std::string>()) front.push_back(&p);
  if (front.empty()) return;
  s << "<polyline class=\"front\" fill=\"none\" stroke=\"#222\" stroke-width=\"1.5\" points=\"" << px(front[0]->cx)
    << "," << px(l.plot_top) << " ";
  for (std::size_t i = 0; i < front.size(); ++i) {
    if (i) s << px(front[i]->cx) << "," << px(front[i - 1]->cy) << " ";
    s << px(front[i]->cx) << "," << px(front[i]->cy) << " ";
  }
  s << px(l.plot_right) << "," << px(front.back()->cy) << "\"><title>Pareto front</title></polyline>\n";
}

void write_points(std::ostringstream& s, const json& chart, const std::vector<Placed>& placed) {
  const auto colours = axis_colours(list(chart, "points"));
  for (const Placed& q : placed) {
    const json& p = *q.point;
    const bool pareto = flag(p, "pareto"), boundary = text(p, "boundary") == "largest_passing";
    std::string cls = "point";
    if (pareto) cls += " pareto";
    if (flag(p, "at_floor")) cls += " floor";
    if (boundary) cls += " boundary";
    s << "<circle class=\"" << cls << "\" data-id=\"" << xml_escape(text(p, "id")) << "\" cx=\"" << px(q.cx)
      << "\" cy=\"" << px(q.cy) << "\" r=\"" << kPointRadius << "\" fill=\"" << colours.at(text(p, "axis"))
      << "\" stroke=\"" << (pareto ? "#111" : "white") << "\" stroke-width=\"" << (pareto ? 2 : 1) << "\"><title>"
      << xml_escape(point_tip(p, chart)) << "</title></circle>\n";
    if (boundary) write_diamond(s, q.cx, q.cy, kPointRadius + 5, "boundary-mark");
  }
}

// One label per place: the knob values of the points there.
void write_labels(std::ostringstream& s, const std::vector<Placed>& placed, const Layout& l) {
  std::vector<Box> taken;
  for (const Placed& q : placed)
    taken.push_back({q.cx - kPointRadius, q.cy - kPointRadius, q.cx + kPointRadius, q.cy + kPointRadius});
  for (const auto& group : by_place(placed)) {
    const std::string label = label_text(group);
    const Box b = label_box(group[0]->cx, group[0]->cy, kLabelCharWidth * double(label.size()), taken, l);
    taken.push_back(b);
    const bool boundary = label.find("(largest passing)") != std::string::npos;
    s << "<text class=\"label\" x=\"" << px(b.x0) << "\" y=\"" << px(b.y1 - 2) << "\" font-size=\"11\""
      << (boundary ? std::string(" fill=\"") + kBoundaryColour + "\"" : "") << ">" << xml_escape(label)
      << "</text>\n";
  }
}

}  // namespace talus::api::chart_detail
