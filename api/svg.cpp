// The SVG occurrence diagram (svg.h).
#include "svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace talus::api {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') out += ' ';
        else out += c;
    }
  }
  return out;
}

namespace {

std::string num(double v, const char* f = "%g") {
  char b[40];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string px(double v) { return num(v, "%.1f"); }

// Axis range around grid values: half a (smallest) step beyond the extremes.
struct Axis {
  double lo, hi;
  double pixel_lo, pixel_hi;
  double operator()(double v) const {
    return pixel_lo + (v - lo) / (hi - lo) * (pixel_hi - pixel_lo);
  }
};

Axis axis_for(const std::vector<double>& values, double p0, double p1) {
  double lo = values.empty() ? 0 : values.front(), hi = values.empty() ? 1 : values.back();
  double step = hi - lo;
  for (std::size_t i = 1; i < values.size(); ++i) step = std::min(step, values[i] - values[i - 1]);
  if (!(step > 0)) step = std::max(1.0, std::fabs(lo) * 0.2);
  return {lo - step / 2, hi + step / 2, p0, p1};
}

// The page: a plot frame with room for the title above, the axis labels below and left, and
// the legend right [px].
struct Layout {
  double width = 720, height = 560, left = 80, right = 190, top = 78, bottom = 70;
};

// The title, the criteria and whether every case is complete (else which are not).
void write_header(std::ostringstream& s, const orch::Diagram& d, const std::string& id, const std::string& name,
                  const Layout& page) {
  const std::string title = "Bouncing occurrence diagram: " + (name.empty() ? id : name + " (" + id + ")");
  s << "<title>" << xml_escape(title) << "</title>\n";
  s << "<text x=\"" << page.left << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">" << xml_escape(title)
    << "</text>\n";
  s << "<text x=\"" << page.left << "\" y=\"44\">criteria: alpha_cri = " << num(d.criteria.alpha_cri)
    << " (local: min window force &lt;= alpha_cri W), p_cri = " << num(d.criteria.p_cri)
    << " (case: n/N &gt;= p_cri)</text>\n";
  // At most this many incomplete cases are named.
  constexpr std::size_t kNamedCases = 20;
  std::string status;
  if (d.incomplete.empty()) {
    status = "complete: all " + std::to_string(d.cases.size()) + " cases";
  } else {
    status = std::to_string(d.incomplete.size()) + " of " + std::to_string(d.cases.size()) +
             " cases incomplete (verdicts from the locations done so far): case";
    status += d.incomplete.size() > 1 ? "s " : " ";
    for (std::size_t i = 0; i < d.incomplete.size() && i < kNamedCases; ++i)
      status += (i ? ", " : "") + std::to_string(d.incomplete[i]);
    if (d.incomplete.size() > kNamedCases) status += ", ...";
  }
  s << "<text x=\"" << page.left << "\" y=\"62\" fill=\"" << (d.incomplete.empty() ? "#333" : "#b35900") << "\">"
    << xml_escape(status) << "</text>\n";
}

// Frame, grid lines, ticks and axis labels.
void write_axes(std::ostringstream& s, const orch::Diagram& d, const Axis& x, const Axis& y, const Layout& page) {
  s << "<rect x=\"" << px(x.pixel_lo) << "\" y=\"" << px(y.pixel_hi) << "\" width=\"" << px(x.pixel_hi - x.pixel_lo)
    << "\" height=\"" << px(y.pixel_lo - y.pixel_hi) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (double v : d.radii) {
    s << "<line x1=\"" << px(x(v)) << "\" y1=\"" << px(y.pixel_hi) << "\" x2=\"" << px(x(v)) << "\" y2=\""
      << px(y.pixel_lo) << "\" stroke=\"#eee\"/>\n";
    s << "<text x=\"" << px(x(v)) << "\" y=\"" << px(y.pixel_lo + 18) << "\" text-anchor=\"middle\">" << num(v)
      << "</text>\n";
  }
  for (double v : d.thicknesses) {
    s << "<line x1=\"" << px(x.pixel_lo) << "\" y1=\"" << px(y(v)) << "\" x2=\"" << px(x.pixel_hi) << "\" y2=\""
      << px(y(v)) << "\" stroke=\"#eee\"/>\n";
    s << "<text x=\"" << px(x.pixel_lo - 8) << "\" y=\"" << px(y(v) + 4) << "\" text-anchor=\"end\">" << num(v)
      << "</text>\n";
  }
  s << "<text x=\"" << px((x.pixel_lo + x.pixel_hi) / 2) << "\" y=\"" << px(page.height - 24)
    << "\" text-anchor=\"middle\" font-size=\"14\">boulder radius R_b / R_m</text>\n";
  s << "<text transform=\"translate(24 " << px((y.pixel_lo + y.pixel_hi) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"14\">layer thickness H / R_m</text>\n";
}

// The boundary: through the midpoints between the last bouncing and the first non-bouncing H of
// each radius; "above" / "below" drawn at the edge of the plot.
void write_boundary(std::ostringstream& s, const orch::Diagram& d, const Axis& x, const Axis& y) {
  std::vector<std::pair<double, double>> pts;
  for (const orch::BoundaryPoint& b : d.boundary) {
    double h;
    if (b.kind == "between") h = *b.thickness_rm;
    else if (b.kind == "above") h = y.hi;
    else if (b.kind == "below") h = y.lo;
    else continue;
    pts.push_back({x(b.radius_rm), y(h)});
  }
  if (pts.empty()) return;
  s << "<polyline fill=\"none\" stroke=\"#222\" stroke-width=\"2.5\" stroke-dasharray=\"8 4\" points=\"";
  for (auto& [px_, py_] : pts) s << px(px_) << "," << px(py_) << " ";
  s << "\"><title>regime boundary</title></polyline>\n";
}

// The colour of everything that says "outside the model's validity".
constexpr const char* kValidityColour = "#e66101";
// The colours of the two verdicts.
constexpr const char* kBounceColour = "#d7301f";
constexpr const char* kNoBounceColour = "#2166ac";

// Hatch patterns in the verdicts' colours: a verdict its interval does not carry past p_cri is
// drawn hatched (common/verdict_confidence.h). Ids prefixed: the dashboard inlines the SVG.
void write_hatches(std::ostringstream& s) {
  s << "<defs>";
  for (const auto& [id, colour] : {std::pair{"diagram-hatch-bounce", kBounceColour},
                                   std::pair{"diagram-hatch-no-bounce", kNoBounceColour}})
    s << "<pattern id=\"" << id << "\" width=\"4\" height=\"4\" patternUnits=\"userSpaceOnUse\" "
      << "patternTransform=\"rotate(45)\"><rect width=\"4\" height=\"4\" fill=\"white\"/><line x1=\"0\" y1=\"0\" "
      << "x2=\"0\" y2=\"4\" stroke=\"" << colour << "\" stroke-width=\"1.5\"/></pattern>";
  s << "</defs>\n";
}

// A verdict that is not significant: its mark hatched, with a "?" over it; at (x, y), size r
// [px]; `role` its class (cells: "unsure", the legend: "legend-unsure").
void write_unsure_mark(std::ostringstream& s, bool bounce, double x, double y, double r, const char* role) {
  const char* colour = bounce ? kBounceColour : kNoBounceColour;
  if (bounce)
    s << "<circle class=\"" << role << "\" cx=\"" << px(x) << "\" cy=\"" << px(y) << "\" r=\"" << px(r)
      << "\" fill=\"url(#diagram-hatch-bounce)\" stroke=\"" << colour << "\" stroke-width=\"1.5\"/>";
  else
    s << "<rect class=\"" << role << "\" x=\"" << px(x - r) << "\" y=\"" << px(y - r) << "\" width=\"" << px(2 * r)
      << "\" height=\"" << px(2 * r) << "\" fill=\"url(#diagram-hatch-no-bounce)\" stroke=\"" << colour
      << "\" stroke-width=\"1.5\"/>";
  const double size = std::max(9.0, 1.3 * r);
  s << "<text x=\"" << px(x) << "\" y=\"" << px(y + 0.35 * size) << "\" text-anchor=\"middle\" font-size=\"" << px(size)
    << "\" font-weight=\"bold\" fill=\"" << colour
    << "\" stroke=\"white\" stroke-width=\"2.5\" paint-order=\"stroke\">?</text>";
}

// "; the 95 % interval of the bounce fraction [a, b] (each of K looks at L %): (not) significant
// against p_cri", "" when no location is done.
std::string confidence_tip(const orch::CaseResult& c, double p_cri) {
  const common::VerdictConfidence& v = c.confidence;
  if (!v.significant) return "";
  return "; the " + num(100 * v.level) + " % interval of the bounce fraction [" + num(v.interval.low, "%.3g") + ", " +
         num(v.interval.high, "%.3g") + "] (each of " + std::to_string(v.looks) + " looks at " +
         num(100 * v.look_level, "%.4g") + " %): " + (*v.significant ? "significant" : "not significant") +
         " against p_cri = " + num(p_cri);
}

// The outside-validity marker: a filled triangle with a "!" at (x, y), size r [px]; `role` its
// class (cells: "outside-validity", the legend: "legend-outside-validity").
void write_validity_marker(std::ostringstream& s, double x, double y, double r, const char* role) {
  s << "<path class=\"" << role << "\" d=\"M " << px(x) << " " << px(y - r) << " L " << px(x + r) << " "
    << px(y + 0.8 * r) << " L " << px(x - r) << " " << px(y + 0.8 * r) << " Z\" fill=\"" << kValidityColour
    << "\" stroke=\"white\" stroke-width=\"1\"/><text x=\"" << px(x) << "\" y=\"" << px(y + 0.65 * r)
    << "\" text-anchor=\"middle\" font-size=\"" << px(1.3 * r) << "\" font-weight=\"bold\" fill=\"white\">!</text>";
}

// "k of N jobs outside the model's validity (overlap a, lateral_walls b)", "" when none.
std::string validity_tip(const orch::CaseResult& c) {
  if (!c.outside_validity.any()) return "";
  std::string tip = "; " + std::to_string(c.outside_validity.jobs) + " of " + std::to_string(c.locations) +
                    " jobs outside the model's validity (";
  bool first = true;
  for (const auto& [limit, n] : c.outside_validity.by_limit)
    if (n > 0) {
      tip += (first ? "" : ", ") + limit + " " + std::to_string(n);
      first = false;
    }
  return tip + ")";
}

// One mark per case, sized to the grid (between 4 and 14 px), with its counts and its interval
// as a tooltip; a verdict that is not significant is drawn hatched with a "?"; a case with a job
// outside the model's validity also carries the validity marker at its upper right.
void write_marks(std::ostringstream& s, const orch::Diagram& d, const Axis& x, const Axis& y) {
  const double per_radius = (x.pixel_hi - x.pixel_lo) / (2.5 * double(std::max<std::size_t>(1, d.radii.size())));
  const double per_thickness = (y.pixel_lo - y.pixel_hi) / (2.5 * double(std::max<std::size_t>(1, d.thicknesses.size())));
  const double r = std::clamp(std::min(per_radius, per_thickness), 4.0, 14.0);
  for (const orch::CaseResult& c : d.cases) {
    const double cx = x(c.spec.radius_rm), cy = y(c.spec.thickness_rm);
    const std::string done = std::to_string(c.counts.done);
    const std::string tip = "case " + std::to_string(c.spec.index) + ": R_b/R_m = " + num(c.spec.radius_rm) +
                            ", H/R_m = " + num(c.spec.thickness_rm) + ", " + std::to_string(c.bounced) + "/" + done +
                            " locations bounce" +
                            (c.complete ? "" : " (" + done + " of " + std::to_string(c.locations) + " done)") +
                            confidence_tip(c, d.criteria.p_cri) + validity_tip(c);
    s << "<g opacity=\"" << (c.complete ? "1" : "0.45") << "\"><title>" << xml_escape(tip) << "</title>";
    if (!c.bounce) {
      s << "<circle cx=\"" << px(cx) << "\" cy=\"" << px(cy) << "\" r=\"" << px(r * 0.8)
        << "\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"3 2\"/>";
      s << "<text x=\"" << px(cx) << "\" y=\"" << px(cy + 4) << "\" text-anchor=\"middle\" fill=\"#999\">?</text>";
    } else if (!c.confidence.significant.value_or(false)) {
      write_unsure_mark(s, *c.bounce, cx, cy, r, "unsure");
    } else if (*c.bounce) {
      s << "<circle cx=\"" << px(cx) << "\" cy=\"" << px(cy) << "\" r=\"" << px(r) << "\" fill=\"" << kBounceColour
        << "\"/>";
    } else {
      s << "<rect x=\"" << px(cx - r) << "\" y=\"" << px(cy - r) << "\" width=\"" << px(2 * r) << "\" height=\""
        << px(2 * r) << "\" fill=\"none\" stroke=\"" << kNoBounceColour << "\" stroke-width=\"2.5\"/>";
    }
    if (c.outside_validity.any()) write_validity_marker(s, cx + r, cy - r, std::max(5.0, 0.7 * r), "outside-validity");
    s << "</g>\n";
  }
}

// The legend: the three marks, a partial case, the boundary line, the validity marker and a
// verdict that is not significant at the diagram's confidence.
void write_legend(std::ostringstream& s, const orch::Diagram& d, const Layout& page) {
  const double lx = page.width - page.right + 24, ly = page.top + 10;
  s << "<circle cx=\"" << lx << "\" cy=\"" << ly << "\" r=\"7\" fill=\"" << kBounceColour << "\"/><text x=\""
    << lx + 14 << "\" y=\"" << ly + 4 << "\">bounce</text>\n";
  s << "<rect x=\"" << lx - 7 << "\" y=\"" << ly + 18 << "\" width=\"14\" height=\"14\" fill=\"none\" stroke=\""
    << kNoBounceColour << "\" stroke-width=\"2.5\"/><text x=\"" << lx + 14 << "\" y=\"" << ly + 29
    << "\">no bounce</text>\n";
  s << "<circle cx=\"" << lx << "\" cy=\"" << ly + 50 << "\" r=\"6\" fill=\"none\" stroke=\"#999\" "
       "stroke-dasharray=\"3 2\"/><text x=\""
    << lx + 14 << "\" y=\"" << ly + 54 << "\">no result yet</text>\n";
  s << "<rect x=\"" << lx - 7 << "\" y=\"" << ly + 68 << "\" width=\"14\" height=\"14\" fill=\"" << kBounceColour
    << "\" opacity=\"0.45\"/><text x=\""
    << lx + 14 << "\" y=\"" << ly + 79 << "\">partial case</text>\n";
  s << "<line x1=\"" << lx - 8 << "\" y1=\"" << ly + 100 << "\" x2=\"" << lx + 8 << "\" y2=\"" << ly + 100
    << "\" stroke=\"#222\" stroke-width=\"2.5\" stroke-dasharray=\"8 4\"/><text x=\"" << lx + 14 << "\" y=\""
    << ly + 104 << "\">boundary</text>\n";
  write_validity_marker(s, lx, ly + 122, 7, "legend-outside-validity");
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 126 << "\">outside validity</text>\n";
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 140 << "\" font-size=\"10\" fill=\"#555\">"
    << "jobs past the model's limits:</text>\n";
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 152 << "\" font-size=\"10\" fill=\"#555\">"
    << "overlap, lateral walls felt</text>\n";
  write_unsure_mark(s, true, lx, ly + 174, 7, "legend-unsure");
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 178 << "\">not significant</text>\n";
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 192 << "\" font-size=\"10\" fill=\"#555\">"
    << "its " << num(100 * d.confidence) << " % interval of n/N</text>\n";
  s << "<text x=\"" << lx + 14 << "\" y=\"" << ly + 204 << "\" font-size=\"10\" fill=\"#555\">"
    << "reaches across p_cri</text>\n";
}

}  // namespace

std::string diagram_svg(const orch::Diagram& d, const std::string& id, const std::string& name) {
  const Layout page;
  const Axis x = axis_for(d.radii, page.left, page.width - page.right);
  const Axis y = axis_for(d.thicknesses, page.height - page.bottom, page.top);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << page.width << "\" height=\"" << page.height
    << "\" viewBox=\"0 0 " << page.width << " " << page.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  write_hatches(s);
  write_header(s, d, id, name, page);
  write_axes(s, d, x, y, page);
  write_boundary(s, d, x, y);
  write_marks(s, d, x, y);
  write_legend(s, d, page);
  s << "</svg>\n";
  return s.str();
}

}  // namespace talus::api
