// Internal to the cost-error chart's SVG (study_chart_svg.cpp, chart_axes.cpp, chart_marks.cpp):
// the page's dimensions and colours, the boxes of one page (Layout) and how a coordinate is
// written. Not an API.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace talus::api::chart_detail {

// The page [px]: the title above, the failed band between the title and the plot, the plot,
// the tick labels, x title and the lists of variants not plotted below, legend and boundary box
// right of the plot.
inline constexpr double kWidth = 980;
inline constexpr double kPlotLeft = 112;         // room for the y tick labels and title (two lines)
inline constexpr double kPanelWidth = 310;       // the legend and boundary box, right of the plot
inline constexpr double kPanelGap = 24;          // between the plot and the panel
inline constexpr double kHeaderHeight = 58;      // title and summary line
inline constexpr double kPlotHeight = 420;
inline constexpr double kBandRowHeight = 20;     // one row of failed marks
inline constexpr double kBandPadding = 8;
inline constexpr double kBandGap = 10;           // between the band and the plot
inline constexpr double kBelowPlot = 60;         // tick labels and the x title
inline constexpr double kNoteLineHeight = 16;    // a line of the lists under the plot
inline constexpr double kPanelLineHeight = 18;
inline constexpr double kMargin = 16;
inline constexpr double kCharWidth = 6.6;        // a 12 px sans-serif character, roughly
inline constexpr double kPointRadius = 5;

inline constexpr const char* kBoundaryColour = "#b2182b";
inline constexpr const char* kFailedColour = "#d7301f";

// The page's boxes.
struct Layout {
  double plot_left = kPlotLeft, plot_right = kWidth - kPanelWidth - kPanelGap;
  double band_top = kHeaderHeight, plot_top = 0, plot_bottom = 0, height = 0;
  std::vector<std::vector<std::size_t>> band_rows;  // failed variants per row of the band
  std::vector<std::string> notes;                   // lines under the plot
};

// A coordinate: "%.1f", "0" when not finite (never "nan" in the output).
inline std::string px(double v) {
  if (!std::isfinite(v)) return "0";
  char b[40];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace talus::api::chart_detail
