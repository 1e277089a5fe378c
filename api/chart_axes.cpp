// The cost-error chart's log axes (chart_axes.h).
#include "chart_axes.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "svg.h"

namespace talus::api::chart_detail {

namespace {

constexpr double kYTitleX = 18;           // the y title's first line, and the step to its second
constexpr double kYTitleLine = 16;
constexpr double kLogPadding = 0.15;      // decades of room around the data
constexpr double kFloorLabelRoom = 0.3;   // decades above the floor without a decade label
constexpr double kMaxMinorDecades = 6;    // minor ticks (2..9 x 10^k) up to this span
constexpr double kMaxDecadeLabelsX = 9;   // beyond, every other decade labelled (or fewer)
constexpr double kMaxDecadeLabelsY = 12;

// Whole decades around [min, max] (at least one), or 1..10 without data.
LogAxis decade_axis(double min, double max, double p0, double p1) {
  if (!(min > 0) || !(max >= min) || !std::isfinite(max)) return {0, 1, p0, p1};
  const double lo = std::floor(std::log10(min) - kLogPadding), hi = std::ceil(std::log10(max) + kLogPadding);
  return {lo, std::max(hi, lo + 1), p0, p1};
}

// The decades labelled plainly (0.001 ... 10000); an axis reaching past them labels every
// decade as a power of ten.
constexpr int kPlainDecades[] = {-3, 4};

bool plain_decades(const LogAxis& a) {
  return std::ceil(a.lo) >= kPlainDecades[0] && std::floor(a.hi) <= kPlainDecades[1];
}

// 10^e: plain ("0.01", "1000") or 10 with a superscript e.
std::string decade_text(int e, bool plain) {
  if (plain) return format_number(std::pow(10.0, e));
  return "10<tspan dy=\"-6\" font-size=\"9\">" + std::to_string(e) + "</tspan>";
}

// Every how many decades a label goes, for at most `labels` of them.
int decade_step(const LogAxis& a, double labels) { return std::max(1, int(std::ceil((a.hi - a.lo) / labels))); }

void write_x_ticks(std::ostringstream& s, const LogAxis& x, const Layout& l) {
  const int step = decade_step(x, kMaxDecadeLabelsX);
  for (int e = int(std::ceil(x.lo)); e <= int(std::floor(x.hi)); ++e) {
    if (e % step != 0) continue;
    const double at = x.at_decade(e);
    s << "<line class=\"grid\" x1=\"" << px(at) << "\" y1=\"" << px(l.plot_top) << "\" x2=\"" << px(at) << "\" y2=\""
      << px(l.plot_bottom) << "\" stroke=\"#e4e4e4\"/>\n";
    s << "<text class=\"xtick\" x=\"" << px(at) << "\" y=\"" << px(l.plot_bottom + 18) << "\" text-anchor=\"middle\">"
      << decade_text(e, plain_decades(x)) << "</text>\n";
  }
  if (x.hi - x.lo > kMaxMinorDecades) return;
  for (int e = int(std::floor(x.lo)); e < int(std::ceil(x.hi)); ++e)
    for (int m = 2; m <= 9; ++m) {
      const double v = m * std::pow(10.0, e);
      if (std::log10(v) <= x.lo || std::log10(v) >= x.hi) continue;
      s << "<line class=\"minor\" x1=\"" << px(x(v)) << "\" y1=\"" << px(l.plot_bottom) << "\" x2=\"" << px(x(v))
        << "\" y2=\"" << px(l.plot_bottom - 4) << "\" stroke=\"#333\"/>\n";
    }
}

void write_y_ticks(std::ostringstream& s, const Axes& a, const Layout& l, const char* floor_text) {
  const double floor_decade = a.floor_shown ? std::log10(a.floor) : -HUGE_VAL;
  const int step = decade_step(a.y, kMaxDecadeLabelsY);
  for (int e = int(std::ceil(a.y.lo)); e <= int(std::floor(a.y.hi)); ++e) {
    if (e % step != 0 || e < floor_decade + kFloorLabelRoom) continue;  // below the floor, or on its label
    const double at = a.y.at_decade(e);
    s << "<line class=\"grid\" x1=\"" << px(l.plot_left) << "\" y1=\"" << px(at) << "\" x2=\"" << px(l.plot_right)
      << "\" y2=\"" << px(at) << "\" stroke=\"#e4e4e4\"/>\n";
    s << "<text class=\"ytick\" x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(at + 4) << "\" text-anchor=\"end\">"
      << decade_text(e, plain_decades(a.y)) << "</text>\n";
  }
  if (!a.floor_shown) return;
  const double at = a.y(a.floor);
  s << "<line class=\"floor-line\" x1=\"" << px(l.plot_left) << "\" y1=\"" << px(at) << "\" x2=\"" << px(l.plot_right)
    << "\" y2=\"" << px(at) << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>\n";
  s << "<text class=\"ytick floor\" x=\"" << px(l.plot_left - 8) << "\" y=\"" << px(at + 4)
    << "\" text-anchor=\"end\">" << floor_text << "</text>\n";
}

// A title in one line, or two (split at the space nearest the middle) when longer than `room` px.
std::vector<std::string> split_title(const std::string& title, double room) {
  if (kCharWidth * double(title.size()) <= room) return {title};
  auto off_middle = [&](std::size_t i) { return std::abs(long(2 * i) - long(title.size())); };
  std::size_t best = std::string::npos;
  for (std::size_t i = title.find(' '); i != std::string::npos; i = title.find(' ', i + 1))
    if (best == std::string::npos || off_middle(i) < off_middle(best)) best = i;
  if (best == std::string::npos) return {title};
  return {title.substr(0, best), title.substr(best + 1)};
}

}  // namespace

Axes axes_of(const json& chart, const Layout& l) {
  const json& points = list(chart, "points");
  Axes a;
  a.floor = number_or(chart, "floor", kEmptyFloor);
  a.floor_shown = any_at_floor(points);
  double x0 = HUGE_VAL, x1 = 0, y0 = HUGE_VAL, y1 = 0;
  for (const json& p : points) {
    const double x = number_or(p, "x", 0), y = number_or(p, "y_plot", 0);
    if (x > 0) x0 = std::min(x0, x), x1 = std::max(x1, x);
    if (y > 0) y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  a.x = decade_axis(x0, x1, l.plot_left, l.plot_right);
  a.y = decade_axis(y0, y1, l.plot_bottom, l.plot_top);
  // Above the floor, nothing lies lower: the axis starts just under it.
  if (a.floor_shown && a.floor > 0) a.y.lo = std::min(a.y.hi - 1, std::log10(a.floor) - kLogPadding);
  return a;
}

void write_axes(std::ostringstream& s, const json& chart, const Axes& a, const Layout& l) {
  if (list(chart, "points").empty())
    s << "<text class=\"empty\" x=\"" << px((l.plot_left + l.plot_right) / 2) << "\" y=\""
      << px((l.plot_top + l.plot_bottom) / 2) << "\" text-anchor=\"middle\" font-size=\"14\" fill=\"#888\">"
      << "no variant to plot</text>\n";
  s << "<rect class=\"frame\" x=\"" << px(l.plot_left) << "\" y=\"" << px(l.plot_top) << "\" width=\""
    << px(l.plot_right - l.plot_left) << "\" height=\"" << px(l.plot_bottom - l.plot_top)
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  write_x_ticks(s, a.x, l);
  write_y_ticks(s, a, l, text(chart, "metric") == kEnergyDrift ? "0" : "0 (exact)");
  s << "<text class=\"x-title\" x=\"" << px((l.plot_left + l.plot_right) / 2) << "\" y=\"" << px(l.plot_bottom + 44)
    << "\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(text(chart, "x_label")) << " (log scale)</text>\n";
  const auto lines = split_title(text(chart, "y_label") + " (log scale)", l.plot_bottom - l.plot_top);
  for (std::size_t i = 0; i < lines.size(); ++i)
    s << "<text class=\"y-title\" transform=\"translate(" << px(kYTitleX + kYTitleLine * double(i)) << " "
      << px((l.plot_top + l.plot_bottom) / 2) << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">"
      << xml_escape(lines[i]) << "</text>\n";
}

}  // namespace talus::api::chart_detail
