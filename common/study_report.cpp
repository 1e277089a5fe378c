#include "common/study_report.h"

#include <cmath>
#include <cstdio>

#include "common/axis_boundary.h"
#include "common/numbers.h"
#include "common/pareto.h"
#include "common/study_knobs.h"

namespace talus::common {

namespace {

using nlohmann::json;

json optional_json(const std::optional<double>& v) { return v ? json_number(*v) : json(nullptr); }
json optional_json(const std::optional<bool>& v) { return v ? json(*v) : json(nullptr); }

json cost_json(const Cost& c) {
  return {{"wall", c.wall},   {"core_seconds", c.core_seconds}, {"particle_steps", c.particle_steps},
          {"steps", c.steps}, {"grains", c.grains},             {"simulated", c.simulated},
          {"runs", c.runs}};
}

json comparison_json(const VariantComparison& c) {
  json j = {{"status", c.status},
            {"cost", cost_json(c.cost)},
            {"energy_drift", {{"mean", optional_json(c.drift.mean)}, {"worst", optional_json(c.drift.worst)}}},
            {"failure", nullptr},
            {"errors", nullptr}};
  if (c.status == "failed")
    j["failure"] = {{"code", c.code}, {"message", c.message}, {"location", c.failed_location}};
  if (!c.errors.empty()) {
    j["errors"] = json::object();
    for (const MetricError& e : c.errors)
      j["errors"][e.metric] = {{"mean", optional_json(e.mean)},       {"worst", optional_json(e.worst)},
                               {"of_mean", optional_json(e.of_mean)}, {"compared", e.compared},
                               {"reason", e.reason.empty() ? json(nullptr) : json(e.reason)}};
  }
  const VerdictAgreement& a = c.verdicts;
  j["verdicts"] = {{"local", optional_json(a.local)},
                   {"cases", optional_json(a.cases)},
                   {"at_alpha_cri", optional_json(a.at_alpha_cri)},
                   {"variant_bounces", optional_json(a.variant_bounces)},
                   {"reference_bounces", optional_json(a.reference_bounces)},
                   {"disagree_alphas", a.disagree},
                   {"reason", a.reason.empty() ? json(nullptr) : json(a.reason)}};
  return j;
}

// The variants whose settings differ from the reference's at `knob` alone (or nowhere).
bool on_axis(const json& settings, const json& ref, const std::string& knob) {
  for (const std::string& k : knob_names()) {
    if (k == knob) continue;
    const json a = settings.contains(k) ? settings[k] : json(), b = ref.contains(k) ? ref[k] : json();
    if (a != b) return false;
  }
  return true;
}

json boundaries(const StudyPlan& p, const json& variants) {
  json out = json::object();
  const json& ref = p.reference().settings;
  for (const auto& [knob, values] : p.normalized["axes"].items()) {
    std::vector<AxisTrial> trials;
    for (std::size_t k = 0; k < p.variants.size(); ++k) {
      const StudyVariant& v = p.variants[k];
      const std::string status = variants[k]["status"];
      if (status == "pending" || !v.settings.contains(knob) || !on_axis(v.settings, ref, knob)) continue;
      if (const auto x = knob_number(knob, v.settings[knob])) trials.push_back({*x, status == "done"});
    }
    if (trials.empty()) continue;  // not a numeric axis
    const AxisBoundary b = axis_boundary(trials);
    out[knob] = {{"largest_passing", optional_json(b.largest_passing)},
                 {"smallest_failing", optional_json(b.smallest_failing)},
                 {"monotonic", b.monotonic}};
  }
  return out;
}

const char* const kCostFields[] = {"wall", "core_seconds", "particle_steps", "steps", "grains", "simulated"};

}  // namespace

json study_report(const StudyPlan& p, const Outcomes& outcomes) {
  const json& n = p.normalized;
  json variants = json::array();
  for (const StudyVariant& v : p.variants) {
    json j = {{"id", v.id},
              {"axis", v.axis},
              {"value", v.value},
              {"value_text", v.axis == "reference" || v.axis == "grid" ? v.id : knob_value_text(v.axis, v.value)},
              {"pointer", v.pointer},
              {"settings", v.settings},
              {"locations", v.locations.size()},
              {"scenes", v.scenes},
              {"same_as_reference", v.same_as_reference}};
    j.update(comparison_json(compare_variant(p, v, outcomes)));
    variants.push_back(std::move(j));
  }
  const std::string metric = n["analysis"]["metric"], cost = n["analysis"]["cost"];
  std::vector<TradeOff> points;
  for (const json& v : variants) {
    const json* e = v["errors"].is_object() ? &v["errors"][metric]["mean"] : nullptr;
    const bool usable = v["status"] == "done" && e && e->is_number();
    points.push_back({usable ? v["cost"][cost].get<double>() : NAN, usable ? e->get<double>() : NAN});
  }
  json front = json::array();
  for (std::size_t i : pareto_front(points)) {
    variants[i]["pareto"] = true;
    front.push_back(variants[i]["id"]);
  }
  for (json& v : variants)
    if (!v.contains("pareto")) v["pareto"] = false;
  std::size_t done = 0;
  for (const std::string& h : p.runs) done += outcomes.count(h);
  return {{"study",
           {{"name", n["name"]}, {"hash", p.hash}, {"design", n["design"]}, {"reference", p.reference().settings},
            {"variants", p.variants.size()}, {"distinct_runs", p.runs.size()}, {"runs_done", done}}},
          {"variants", variants},
          {"pareto", {{"metric", metric}, {"cost", cost}, {"error", "mean"}, {"front", front}}},
          {"boundaries", boundaries(p, variants)}};
}

std::string study_csv(const json& report) {
  std::vector<std::string> head = {"id", "axis", "value", "status", "locations", "same_as_reference"};
  for (const char* c : kCostFields) head.push_back(c);
  head.push_back("energy_drift_mean");
  head.push_back("energy_drift_worst");
  for (const std::string& m : compared_metrics())
    for (const char* s : {"_mean", "_worst", "_of_mean"}) head.push_back(m + s);
  for (const char* c : {"local_agreement", "case_agreement", "case_agrees_at_alpha_cri", "pareto", "error_code",
                        "error_message"})
    head.push_back(c);
  std::string out = csv_line(head);
  for (const json& v : report["variants"]) {
    std::vector<std::string> row = {csv_field(v["id"]), v["axis"], csv_field(v["value_text"]), v["status"],
                                    std::to_string(v["locations"].get<int>()), csv_json(v["same_as_reference"])};
    for (const char* c : kCostFields) row.push_back(csv_json(v["cost"][c]));
    row.push_back(csv_json(v["energy_drift"]["mean"]));
    row.push_back(csv_json(v["energy_drift"]["worst"]));
    for (const std::string& m : compared_metrics())
      for (const char* s : {"mean", "worst", "of_mean"})
        row.push_back(v["errors"].is_object() ? csv_json(v["errors"][m][s]) : "");
    row.push_back(csv_json(v["verdicts"]["local"]));
    row.push_back(csv_json(v["verdicts"]["cases"]));
    row.push_back(csv_json(v["verdicts"]["at_alpha_cri"]));
    row.push_back(csv_json(v["pareto"]));
    row.push_back(v["failure"].is_object() ? csv_json(v["failure"]["code"]) : "");
    row.push_back(v["failure"].is_object() ? csv_json(v["failure"]["message"]) : "");
    out += csv_line(row);
  }
  return out;
}

namespace {

std::string percent(const json& v) {
  if (!v.is_number()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f%%", 100 * v.get<double>());
  return b;
}

std::string error_cell(const json& v, const char* metric, const char* which) {
  return v["errors"].is_object() ? percent(v["errors"][metric][which]) : "-";
}

}  // namespace

std::string study_table(const json& report) {
  const std::string metric = report["pareto"]["metric"];
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-34s %-7s %5s %10s %8s %9s %9s %9s %9s %6s %5s %s\n", "variant", "status", "locs",
                "part-steps", "core-s", "Fmax mean", "Fmax wrst", "T_imp", "V_reb", "local", "case", "P");
  out += line;
  for (const json& v : report["variants"]) {
    const json& c = v["cost"];
    std::string id = v["id"];
    if (v["same_as_reference"].get<bool>() && id != "reference") id += " (=ref)";
    const std::string status = v["status"];
    std::snprintf(line, sizeof line, "%-34s %-7s %5d %10.3g %8.2f %9s %9s %9s %9s %6s %5s %s\n", id.c_str(),
                  status.c_str(), v["locations"].get<int>(), c["particle_steps"].get<double>(),
                  c["core_seconds"].get<double>(), error_cell(v, "max_f_boul", "mean").c_str(),
                  error_cell(v, "max_f_boul", "worst").c_str(), error_cell(v, "impact_duration", "mean").c_str(),
                  error_cell(v, "rebound_velocity", "mean").c_str(), percent(v["verdicts"]["local"]).c_str(),
                  percent(v["verdicts"]["cases"]).c_str(), v["pareto"].get<bool>() ? "*" : "");
    out += line;
    if (v["failure"].is_object())
      out += "    " + v["failure"]["code"].get<std::string>() + ": " + v["failure"]["message"].get<std::string>() + "\n";
  }
  out += "\nerrors: mean relative error over the locations (worst: the largest); local/case: verdict agreement over "
         "alpha_cri in [0, 0.2]; P: on the Pareto front of " +
         report["pareto"]["cost"].get<std::string>() + " against the " + metric + " error\n";
  for (const auto& [knob, b] : report["boundaries"].items()) {
    auto text = [](const json& x) { return x.is_number() ? short_number(x.get<double>()) : std::string("none"); };
    out += "stability of " + knob + ": largest passing " + text(b["largest_passing"]) + ", smallest failing " +
           text(b["smallest_failing"]) + (b["monotonic"].get<bool>() ? "" : " (not monotonic)") + "\n";
  }
  return out;
}

}  // namespace talus::common
