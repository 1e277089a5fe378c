// The cost-error chart tests' fixture (test_study_chart*.cpp): a small hand-made study report
// whose fronts can be worked out by hand, and readers of the chart's JSON and of its SVG
// (circles, their classes, tick labels, the text).
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::test {

using nlohmann::json;

// Seven variants of a one-at-a-time study; costs and errors chosen so the fronts can be worked out
// by hand:
//   variant          particle_steps  wall  max_f_boul  rebound_velocity  energy_drift (mean, worst)
//   reference        1000            10    0           0                 0.001, 0.002
//   tsf=0.2 (a)      500             1     0.01        0.04              0.003, 0.02
//   tsf=0.4 (b)      200             5     0.02        0.01              0.01,  0.04
//   tsf=1            failed (unstable)
//   domain=3 (c)     100             2     0.3         undefined         0.002, 0.005
//   domain=5 (d)     300             3     0.05        0.005             (absent)
//   early_stop=true  pending
// The report's own front is for max_f_boul against particle_steps: c, b, a, reference.
inline constexpr const char* kReport = R"({
  "study": {"name": "hand-made", "design": "one_at_a_time", "variants": 7},
  "variants": [
    {"id": "reference", "axis": "reference", "value": {"time_step_factor": 0.1, "domain": 4},
     "value_text": "reference", "status": "done", "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 10, "core_seconds": 10,
              "particle_steps": 1000, "steps": 100, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0, "worst": 0, "of_mean": 0, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0, "worst": 0, "of_mean": 0, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.001, "worst": 0.002}},
    {"id": "time_step_factor=0.2", "axis": "time_step_factor", "value": 0.2, "value_text": "0.2", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 1, "core_seconds": 1,
              "particle_steps": 500, "steps": 50, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.01, "worst": 0.02, "of_mean": 0.005, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.04, "worst": 0.05, "of_mean": 0.01, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.003, "worst": 0.02}},
    {"id": "time_step_factor=0.4", "axis": "time_step_factor", "value": 0.4, "value_text": "0.4", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 5, "core_seconds": 5,
              "particle_steps": 200, "steps": 20, "grains": 9, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.02, "worst": 0.03, "of_mean": 0.01, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.01, "worst": 0.02, "of_mean": 0.01, "compared": 1, "reason": null}},
     "energy_drift": {"mean": 0.01, "worst": 0.04}},
    {"id": "time_step_factor=1", "axis": "time_step_factor", "value": 1, "value_text": "1", "status": "failed",
     "same_as_reference": false, "pareto": false, "errors": null,
     "failure": {"code": "unstable", "message": "unstable at t = 0.03 s: drift 5.1 %, above 5 %", "location": 0},
     "cost": {"wall": 0, "core_seconds": 0, "particle_steps": 0, "steps": 0, "grains": 0, "simulated": 0, "runs": 0},
     "energy_drift": {"mean": null, "worst": null}},
    {"id": "domain=3", "axis": "domain", "value": 3, "value_text": "3", "status": "done",
     "same_as_reference": false, "pareto": true, "failure": null,
     "cost": {"wall": 2, "core_seconds": 2,
              "particle_steps": 100, "steps": 100, "grains": 0, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.3, "worst": 0.5, "of_mean": 0.2, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": null, "worst": null, "of_mean": null, "compared": 0,
                                     "reason": "no rebound in the reference"}},
     "energy_drift": {"mean": 0.002, "worst": 0.005}},
    {"id": "domain=5", "axis": "domain", "value": 5, "value_text": "5", "status": "done",
     "same_as_reference": false, "pareto": false, "failure": null,
     "cost": {"wall": 3, "core_seconds": 3,
              "particle_steps": 300, "steps": 100, "grains": 2, "simulated": 0.3, "runs": 1},
     "errors": {"max_f_boul": {"mean": 0.05, "worst": 0.06, "of_mean": 0.04, "compared": 1, "reason": null},
                "rebound_velocity": {"mean": 0.005, "worst": 0.006, "of_mean": 0.001, "compared": 1, "reason": null}}},
    {"id": "early_stop=true", "axis": "early_stop", "value": true, "value_text": "true", "status": "pending",
     "same_as_reference": false, "pareto": false, "failure": null, "errors": null,
     "cost": {"wall": 0, "core_seconds": 0, "particle_steps": 0, "steps": 0, "grains": 0, "simulated": 0, "runs": 0}}
  ],
  "pareto": {"metric": "max_f_boul", "cost": "particle_steps", "error": "mean",
             "front": ["domain=3", "time_step_factor=0.4", "time_step_factor=0.2", "reference"]},
  "boundaries": {
    "time_step_factor": {"largest_passing": 0.4, "smallest_failing": 1, "monotonic": true},
    "domain": {"largest_passing": 5, "smallest_failing": null, "monotonic": true}
  }
})";

inline json report() { return json::parse(kReport); }

inline std::vector<std::string> ids(const json& list) {
  std::vector<std::string> out;
  for (const json& e : list) out.push_back(e.is_string() ? e.get<std::string>() : e["id"].get<std::string>());
  return out;
}

inline const json& point(const json& chart, const std::string& id) {
  for (const json& p : chart["points"])
    if (p["id"] == id) return p;
  throw std::runtime_error("no point " + id);
}

// The SVG's circles: their attributes by name.
inline std::vector<std::map<std::string, std::string>> circles(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex tag("<circle\\b([^>]*)>"), attribute("([a-zA-Z_:-]+)=\"([^\"]*)\"");
  for (auto t = std::sregex_iterator(svg.begin(), svg.end(), tag); t != std::sregex_iterator(); ++t) {
    std::map<std::string, std::string> a;
    const std::string body = (*t)[1];
    for (auto m = std::sregex_iterator(body.begin(), body.end(), attribute); m != std::sregex_iterator(); ++m)
      a[(*m)[1]] = (*m)[2];
    out.push_back(a);
  }
  return out;
}

inline bool has_class(const std::map<std::string, std::string>& element, const std::string& name) {
  const auto it = element.find("class");
  if (it == element.end()) return false;
  std::istringstream words(it->second);
  for (std::string w; words >> w;)
    if (w == name) return true;
  return false;
}

inline std::vector<std::map<std::string, std::string>> plotted(const std::string& svg) {
  std::vector<std::map<std::string, std::string>> out;
  for (const auto& c : circles(svg))
    if (has_class(c, "point")) out.push_back(c);
  return out;
}

inline const std::map<std::string, std::string>& circle_of(
    const std::vector<std::map<std::string, std::string>>& cs, const std::string& id) {
  for (const auto& c : cs)
    if (c.count("data-id") && c.at("data-id") == id) return c;
  throw std::runtime_error("no circle " + id);
}

// The x (or y) coordinates of the decade tick labels of class `cls` by label text.
inline std::map<std::string, double> ticks(const std::string& svg, const std::string& cls, const char* coordinate) {
  std::map<std::string, double> out;
  const std::regex tag("<text class=\"" + cls + "\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"[^>]*>([^<]*)");
  for (auto t = std::sregex_iterator(svg.begin(), svg.end(), tag); t != std::sregex_iterator(); ++t)
    out[(*t)[3]] = std::stod((*t)[std::string(coordinate) == "x" ? 1 : 2]);
  return out;
}

// The character data of an XML text (tags removed, the five entities decoded).
inline std::string text_of(const std::string& xml) {
  std::string t = std::regex_replace(xml, std::regex("<[^>]*>"), " ");
  for (const auto& [entity, c] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}}) {
    for (std::size_t at = t.find(entity); at != std::string::npos; at = t.find(entity, at + 1))
      t.replace(at, entity.size(), c);
  }
  return t;
}

}  // namespace talus::test
