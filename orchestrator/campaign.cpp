#include "campaign.h"
#include "calibration.h"
#include "location_order.h"
#include "pilot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "common/hash.h"
#include "common/scene_rules.h"
#include "common/schemas.h"

namespace talus::orch {

namespace {

using common::campaign_schema;
using common::hash_text;
using common::with_defaults;
const auto fmt = common::short_number;

}  // namespace

namespace {

// Whether a named case of analysis.cases is case c.
bool is_case(const json& named, const CaseSpec& c) {
  return named["boulder_radius_rm"].get<double>() == c.radius_rm && named["thickness_rm"].get<double>() == c.thickness_rm;
}

// Whether the campaign's analyses run on case c (analysis.cases, or every case).
bool analysed(const json& analysis, const CaseSpec& c) {
  if (!analysis.contains("cases")) return true;
  const json& named = analysis["cases"];
  return std::any_of(named.begin(), named.end(), [&](const json& k) { return is_case(k, c); });
}

// The spec with defaults (only called on specs the schema accepted).
Plan expand(const json& spec) {
  Plan p;
  p.normalized = with_defaults(spec, campaign_schema().document());
  json& fidelity = p.normalized["fidelity"];
  if (fidelity["mode"] == "auto")
    fidelity["auto"] = with_defaults(fidelity.value("auto", json::object()),
                                     campaign_schema().document()["properties"]["fidelity"]["properties"]["auto"]);
  const json& n = p.normalized;
  // The content hash leaves an empty deposition and analysis and the fixed fidelity mode out: a spec hashes as
  // it did before campaigns had these options, and an identical resubmission still finds its
  // live campaign.
  json hashed = n;
  if (hashed["deposition"].empty()) hashed.erase("deposition");
  if (hashed["analysis"].empty()) hashed.erase("analysis");
  if (hashed["fidelity"]["mode"] == "fixed") hashed["fidelity"].erase("mode");
  p.hash = hash_text(hashed.dump());
  p.dimension = n["dimension"].get<int>();
  const json& m = n["medium"];
  const double L = m["length"].get<double>(), W = m["width"].get<double>();
  const double area = n["locations"]["area"].get<double>();
  const int a = n["locations"]["per_side"].get<int>();
  auto coordinate = [&](double centre, int i) {
    return a == 1 ? centre : centre - area / 2 + area * double(i) / double(a - 1);
  };
  if (p.dimension == 2) {
    for (int i = 0; i < a; ++i) p.locations.push_back({i, coordinate(L / 2, i), 0.0});
  } else {
    for (int iy = 0; iy < a; ++iy)
      for (int ix = 0; ix < a; ++ix)
        p.locations.push_back({iy * a + ix, coordinate(L / 2, ix), coordinate(W / 2, iy)});
  }
  for (LocationSpec& l : p.locations) l.rank = l.index;
  if (n["locations"]["adaptive"].get<bool>()) {
    std::vector<Point2> points;
    for (const LocationSpec& l : p.locations) points.push_back({l.x, l.y});
    const std::vector<int> ranks = space_filling_ranks(points);
    for (std::size_t i = 0; i < ranks.size(); ++i) p.locations[i].rank = ranks[i];
  }
  // A sample is determined by the dimension, the medium (box, law, seed), the thickness and the
  // deposition options (one set for the whole campaign).
  const json& deposition = n["deposition"];
  int index = 0;
  for (const json& rb : n["grid"]["boulder_radius_rm"])
    for (const json& h : n["grid"]["thickness_rm"]) {
      CaseSpec c;
      c.index = index++;
      c.radius_rm = rb.get<double>();
      c.thickness_rm = h.get<double>();
      c.sample = sample_key(p.dimension, m, c.thickness_rm, deposition);
      p.cases.push_back(std::move(c));
    }
  return p;
}

// Where in the campaign a violation of one of its scenes comes from.
std::string campaign_pointer(const std::string& scene_pointer, const json& spec, const CaseSpec& c) {
  auto index_of = [&](const char* list, double v) {
    const json& a = spec["grid"][list];
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].get<double>() == v) return std::to_string(i);
    return std::string("0");
  };
  if (scene_pointer == "/medium/thickness_rm")
    return "/grid/thickness_rm/" + index_of("thickness_rm", c.thickness_rm);
  if (scene_pointer == "/boulder/radius_rm")
    return "/grid/boulder_radius_rm/" + index_of("boulder_radius_rm", c.radius_rm);
  if (scene_pointer == "/boulder/x" || scene_pointer == "/boulder/y") return "/locations/area";
  if (scene_pointer == "/kind" || scene_pointer == "/name") return "";
  // /medium/..., /contact/..., /run/..., /criteria/..., /fidelity/..., /deposition/... (the
  // campaign's deposition is the scenes' verbatim: the scene schema's violations keep their pointer)
  return scene_pointer;
}

}  // namespace

std::vector<Violation> campaign_violations(const json& spec, const Limits& limits) {
  std::vector<Violation> v = campaign_schema().validate(spec);
  if (!v.empty() || !spec.is_object()) return v;

  const Plan p = expand(spec);
  const json& n = p.normalized;
  std::set<std::pair<std::string, std::string>> seen;
  auto add = [&](const std::string& pointer, const std::string& message) {
    if (seen.insert({pointer, message}).second) v.push_back({pointer, message});
  };

  const int a = n["locations"]["per_side"].get<int>();
  if (a > 1 && !(n["locations"]["area"].get<double>() > 0))
    add("/locations/area", "must be > 0 when per_side > 1 (the locations would coincide)");
  if (n["locations"].contains("mean_tolerance") && !n["locations"]["adaptive"].get<bool>())
    add("/locations/mean_tolerance", "only with locations.adaptive true (every location runs otherwise)");
  const std::size_t total = p.jobs();
  if (total > limits.max_jobs)
    add("/grid", std::to_string(p.cases.size()) + " cases x " + std::to_string(p.locations.size()) +
                     " locations = " + std::to_string(total) + " jobs, more than the limit of " +
                     std::to_string(limits.max_jobs) + " per campaign");
  if (n.contains("analysis") && n["analysis"].contains("cases")) {
    const json& named = n["analysis"]["cases"];
    for (std::size_t i = 0; i < named.size(); ++i) {
      const bool found =
          std::any_of(p.cases.begin(), p.cases.end(), [&](const CaseSpec& c) { return is_case(named[i], c); });
      if (!found)
        add("/analysis/cases/" + std::to_string(i),
            "R_b/R_m = " + fmt(named[i]["boulder_radius_rm"].get<double>()) + ", H/R_m = " +
                fmt(named[i]["thickness_rm"].get<double>()) + " is not a case of the grid");
    }
  }
  if (!v.empty()) return v;
  for (Violation& pv : pilot_violations(p, spec)) add(pv.pointer, pv.message);
  if (!v.empty()) return v;

  // The engine's checks on the scenes that bound the campaign: every radius at the two extreme
  // locations (the boulder must stay inside the box), every thickness once.
  std::vector<std::pair<const CaseSpec*, const LocationSpec*>> probes;
  const std::size_t nh = n["grid"]["thickness_rm"].size();
  for (std::size_t i = 0; i < p.cases.size(); i += nh) {
    probes.push_back({&p.cases[i], &p.locations.front()});
    probes.push_back({&p.cases[i], &p.locations.back()});
  }
  for (std::size_t j = 0; j < nh; ++j) probes.push_back({&p.cases[j], &p.locations[p.locations.size() / 2]});
  // The analyses' scenes too: the first analysed case's (the extremes above may be none of them).
  if (n.contains("analysis"))
    for (const CaseSpec& c : p.cases)
      if (analysed(n["analysis"], c)) {
        probes.push_back({&c, &p.locations.front()});
        break;
      }
  for (const auto& [c, l] : probes) {
    const json scene = job_scene(p, *c, *l);
    for (const Violation& sv : common::scene_violations(scene)) {
      std::string message = sv.message;
      if (sv.pointer == "/boulder/x" || sv.pointer == "/boulder/y")
        message = "the impact locations (side " + fmt(n["locations"]["area"].get<double>()) +
                  " m around the centre) must keep the boulder R_b = " + fmt(c->radius_rm) +
                  " R_m inside the box: " + sv.message;
      if (sv.pointer == "/medium/thickness_rm") message = "H/R_m = " + fmt(c->thickness_rm) + ": " + message;
      if (sv.pointer == "/boulder/radius_rm") message = "R_b/R_m = " + fmt(c->radius_rm) + ": " + message;
      add(campaign_pointer(sv.pointer, spec, *c), message);
    }
  }
  return v;
}

Plan plan_campaign(const json& spec, const Limits& limits) {
  std::vector<Violation> v = campaign_violations(spec, limits);
  if (!v.empty()) throw InvalidCampaign(std::move(v));
  return expand(spec);
}

std::string sample_key(int dimension, const json& medium, double thickness_rm, const json& deposition) {
  json m = medium;
  m.erase("thickness_rm");
  if (dimension == 2) m.erase("width");
  json keyed = {{"dimension", dimension}, {"medium", m}, {"thickness_rm", thickness_rm}};
  const json& schema = common::scene_schema().document()["properties"]["deposition"];
  const json options = with_defaults(deposition.is_object() ? deposition : json::object(), schema);
  if (options != with_defaults(json::object(), schema)) keyed["deposition"] = options;
  return "s" + hash_text(keyed.dump());
}

json scene_fidelity(const json& fidelity) {
  json f = fidelity;
  f.erase("mode");
  f.erase("auto");
  return f;
}

json job_scene(const Plan& p, const CaseSpec& c, const LocationSpec& l) {
  if (p.kind == kKindCalibration) return calibration_scene(p.normalized, c.index, l.index);
  const json& n = p.normalized;
  json medium = n["medium"];
  medium["thickness_rm"] = c.thickness_rm;
  json boulder = n["boulder"];
  boulder["radius_rm"] = c.radius_rm;
  boulder["x"] = l.x;
  if (p.dimension == 3) boulder["y"] = l.y;
  json scene = {{"name", n["name"].get<std::string>() + " case " + std::to_string(c.index) + " location " +
                             std::to_string(l.index)},
                {"kind", "impact"},
                {"dimension", p.dimension},
                {"medium", medium},
                {"contact", n["contact"]},
                {"boulder", boulder},
                {"run", n["run"]},
                {"criteria",
                 {{"alpha_cri", n["criteria"]["alpha_cri"]},
                  {"alpha_max", n["criteria"]["alpha_max"]},
                  {"window", n["criteria"]["window"]}}},
                {"fidelity", scene_fidelity(n["fidelity"])}};
  const auto deposition = n.find("deposition");
  if (deposition != n.end() && !deposition->empty()) scene["deposition"] = *deposition;
  const auto analysis = n.find("analysis");
  if (analysis != n.end() && analysed(*analysis, c)) {
    json a = *analysis;
    a.erase("cases");
    if (!a.empty()) scene["analysis"] = a;
  }
  return scene;
}

}  // namespace talus::orch
