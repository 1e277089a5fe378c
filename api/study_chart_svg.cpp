// The cost-error chart as SVG (study_chart.h): the page. Its layout, the title and summary, the
// legend, the boundary box and the lists of the variants not plotted, around the log axes
// (chart_axes.h) and the variants' marks (chart_marks.h).
#include "study_chart.h"

#include <algorithm>
#include <sstream>
#include <utility>
#include <vector>

#include "chart_axes.h"
#include "chart_marks.h"
#include "chart_page.h"
#include "study_chart_detail.h"
#include "svg.h"

namespace talus::api {

using namespace chart_detail;

namespace {

// "head: a, b, c" wrapped to lines of at most `chars` characters.
void wrap_into(std::vector<std::string>& lines, const std::string& head, const std::vector<std::string>& items,
               std::size_t chars) {
  if (items.empty()) return;
  std::string line = head + ": ";
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string item = items[i] + (i + 1 < items.size() ? ", " : "");
    if (line.size() + item.size() > chars && line.size() > head.size() + 2) {
      lines.push_back(line);
      line = "    ";
    }
    line += item;
  }
  lines.push_back(line);
}

std::vector<std::string> notes_of(const json& chart, double width) {
  const auto chars = static_cast<std::size_t>(width / kCharWidth);
  // The undefined ones by reason, reasons in the order they come.
  std::vector<std::pair<std::string, std::vector<std::string>>> undefined;
  for (const json& u : list(chart, "undefined")) {
    const std::string reason = text(u, "reason");
    auto it = std::find_if(undefined.begin(), undefined.end(), [&](const auto& r) { return r.first == reason; });
    if (it == undefined.end()) it = undefined.insert(undefined.end(), {reason, {}});
    it->second.push_back(text(u, "id"));
  }
  std::vector<std::string> pending, lines;
  for (const json& p : list(chart, "pending"))
    if (p.is_string()) pending.push_back(p.get<std::string>());
  for (const auto& [reason, ids] : undefined) wrap_into(lines, "not plotted (" + reason + ")", ids, chars);
  wrap_into(lines, "not plotted (pending)", pending, chars);
  return lines;
}

std::vector<std::string> axes_in_order(const json& points) {
  std::vector<std::string> out;
  for (const json& p : points)
    if (std::find(out.begin(), out.end(), text(p, "axis")) == out.end()) out.push_back(text(p, "axis"));
  return out;
}

// The panel's height: the legend, then the boundary box.
double legend_height(const json& chart) {
  const json& points = list(chart, "points");
  return kPanelLineHeight * double(axes_in_order(points).size() + 6 + (any_at_floor(points) ? 1 : 0));
}

// A line of text at (x, y), its leading spaces an indent.
void write_line(std::ostringstream& s, double x, double y, const std::string& line, const char* attributes) {
  const std::size_t indent = std::min(line.find_first_not_of(' '), line.size());
  s << "<text x=\"" << px(x + kCharWidth * double(indent)) << "\" y=\"" << px(y) << "\"" << attributes << ">"
    << xml_escape(line.substr(indent)) << "</text>\n";
}

// The lines of the boundary box: a heading, then per axis its name and its boundary.
std::vector<std::string> boundary_lines(const json& chart) {
  std::vector<std::string> lines = {"stability boundary"};
  const json* b = field(chart, "boundaries");
  if (!b || !b->is_object() || b->empty()) lines.push_back("no numeric axis");
  else
    for (const auto& [knob, e] : b->items()) {
      lines.push_back(knob + ":");
      lines.push_back("  " + text(e, "text"));
    }
  return lines;
}

double boundary_box_height(const json& chart) {
  return kPanelLineHeight * double(boundary_lines(chart).size()) + 10;
}

Layout layout_of(const json& chart) {
  Layout l;
  l.band_rows = band_rows(list(chart, "failed"), l.plot_right - l.plot_left - 2 * kBandPadding);
  const double band = l.band_rows.empty() ? 0 : double(l.band_rows.size()) * kBandRowHeight + 2 * kBandPadding;
  l.plot_top = l.band_top + band + kBandGap;
  l.plot_bottom = l.plot_top + kPlotHeight;
  l.notes = notes_of(chart, kWidth - l.plot_left - kMargin);
  const double below = l.plot_bottom + kBelowPlot + double(l.notes.size()) * kNoteLineHeight + kMargin;
  const double panel = l.plot_top + legend_height(chart) + kPanelLineHeight + boundary_box_height(chart) + kMargin;
  l.height = std::max(below, panel);
  return l;
}

std::string summary_of(const json& chart) {
  const json& points = list(chart, "points");
  const auto exact = std::count_if(points.begin(), points.end(), [](const json& p) { return flag(p, "at_floor"); });
  return std::to_string(list(chart, "variants").size()) + " variants: " + std::to_string(points.size()) +
         " plotted (" + std::to_string(list(chart, "front").size()) + " on the Pareto front, " +
         std::to_string(exact) + " at 0), " + std::to_string(list(chart, "failed").size()) + " failed, " +
         std::to_string(list(chart, "undefined").size()) + " with " + text(chart, "metric") + " undefined, " +
         std::to_string(list(chart, "pending").size()) + " pending";
}

void write_header(std::ostringstream& s, const json& chart, const Layout& l) {
  const std::string metric = text(chart, "metric");
  const std::string what = metric == kEnergyDrift ? "energy drift" : metric + " error";
  const std::string title = "Study " + text(chart, "study") + ": " + what + " against " + text(chart, "cost");
  s << "<title>" << xml_escape(title) << "</title>\n";
  s << "<text class=\"title\" x=\"" << px(l.plot_left) << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">"
    << xml_escape(title) << "</text>\n";
  s << "<text class=\"summary\" x=\"" << px(l.plot_left) << "\" y=\"44\" fill=\"#333\">"
    << xml_escape(summary_of(chart)) << "</text>\n";
}

// The legend: the axes' colours, then the marks.
void write_legend(std::ostringstream& s, const json& chart, const Layout& l) {
  const json& points = list(chart, "points");
  const auto colours = axis_colours(points);
  const double x = l.plot_right + kPanelGap + 10;
  double y = l.plot_top + 10;
  s << "<g class=\"legend\">\n<text x=\"" << px(x - 10) << "\" y=\"" << px(y) << "\" font-weight=\"bold\">"
    << "legend</text>\n";
  auto line = [&](const std::string& what) {
    s << "<text x=\"" << px(x + 16) << "\" y=\"" << px(y + 4) << "\">" << xml_escape(what) << "</text>\n";
  };
  for (const std::string& axis : axes_in_order(points)) {
    y += kPanelLineHeight;
    s << "<circle class=\"legend-axis\" cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"" << kPointRadius
      << "\" fill=\"" << colours.at(axis) << "\"/>";
    line(axis == "reference" ? "reference" : "axis " + axis);
  }
  y += kPanelLineHeight;
  s << "<circle class=\"legend-pareto\" cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"" << kPointRadius
    << "\" fill=\"#bbb\" stroke=\"#111\" stroke-width=\"2\"/>";
  line("on the Pareto front (black ring)");
  y += kPanelLineHeight;
  s << "<polyline class=\"legend-front\" fill=\"none\" stroke=\"#222\" stroke-width=\"1.5\" points=\"" << px(x - 8)
    << "," << px(y - 6) << " " << px(x) << "," << px(y - 6) << " " << px(x) << "," << px(y + 4) << " " << px(x + 8)
    << "," << px(y + 4) << "\"/>";
  line("Pareto front (step line)");
  if (any_at_floor(points)) {
    y += kPanelLineHeight;
    s << "<line class=\"legend-floor\" x1=\"" << px(x - 8) << "\" y1=\"" << px(y) << "\" x2=\"" << px(x + 8)
      << "\" y2=\"" << px(y) << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>";
    line(std::string(text(chart, "metric") == kEnergyDrift ? "0" : "0 (exact)") + ": drawn at " +
         format_number(number_or(chart, "floor", kEmptyFloor)));
  }
  y += kPanelLineHeight;
  write_diamond(s, x, y, 7, "legend-boundary");
  line("largest passing / failing on a boundary axis");
  y += kPanelLineHeight;
  write_cross(s, x, y, 5, "legend-failed", kFailedColour);
  line("failed (band above the plot)");
  s << "</g>\n";
}

void write_boundary_box(std::ostringstream& s, const json& chart, const Layout& l) {
  const std::vector<std::string> lines = boundary_lines(chart);
  const double x = l.plot_right + kPanelGap, y = l.plot_top + legend_height(chart) + kPanelLineHeight;
  s << "<g class=\"boundaries\">\n<rect x=\"" << px(x) << "\" y=\"" << px(y) << "\" width=\""
    << px(kPanelWidth - kMargin) << "\" height=\"" << px(boundary_box_height(chart))
    << "\" fill=\"#fafafa\" stroke=\"" << kBoundaryColour << "\"/>\n";
  for (std::size_t i = 0; i < lines.size(); ++i)
    write_line(s, x + 8, y + 16 + kPanelLineHeight * double(i), lines[i], i ? "" : " font-weight=\"bold\"");
  s << "</g>\n";
}

void write_notes(std::ostringstream& s, const Layout& l) {
  for (std::size_t i = 0; i < l.notes.size(); ++i)
    write_line(s, l.plot_left, l.plot_bottom + kBelowPlot + kNoteLineHeight * double(i), l.notes[i],
               " class=\"not-plotted\" fill=\"#555\"");
}

}  // namespace

std::string study_chart_svg(const json& chart) {
  const Layout l = layout_of(chart);
  const Axes a = axes_of(chart, l);
  const std::vector<Placed> placed = place(list(chart, "points"), a);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(kWidth) << "\" height=\"" << px(l.height)
    << "\" viewBox=\"0 0 " << px(kWidth) << " " << px(l.height) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  write_header(s, chart, l);
  write_failed_band(s, chart, l);
  write_axes(s, chart, a, l);
  write_front(s, chart, placed, l);
  write_points(s, chart, placed);
  write_labels(s, placed, l);
  write_legend(s, chart, l);
  write_boundary_box(s, chart, l);
  write_notes(s, l);
  s << "</svg>\n";
  return s.str();
}

}  // namespace talus::api
