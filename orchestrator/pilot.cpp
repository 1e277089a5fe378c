#include "pilot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "common/numbers.h"
#include "common/protocol.h"
#include "common/schemas.h"
#include "common/study_report.h"
#include "location_order.h"

namespace talus::orch {

const std::vector<std::string>& tuned_knobs() {
  static const std::vector<std::string> k = {"time_step_factor", "domain"};
  return k;
}

namespace {

const auto fmt = common::short_number;

// The box side a study's `domain` knob gives the campaign's fixed box (study.schema.json: a
// number is a square box, L = W in 3D), as the spec writes it.
const json& fixed_side(const json& n) { return n["medium"]["length"]; }

bool square_box(const json& n) {
  return n["dimension"].get<int>() == 2 || n["medium"]["length"].get<double>() == n["medium"]["width"].get<double>();
}

// The candidates of a tuned knob in study terms (domain: the box side for `fixed`).
json study_values(const json& n, const std::string& knob) {
  const json& cands = n["fidelity"]["auto"][knob];
  if (knob != "domain") return cands;
  json out = json::array();
  for (const json& d : cands) out.push_back(d == "fixed" ? fixed_side(n) : d);
  return out;
}

// A study value back in campaign terms.
json campaign_value(const std::string& knob, const json& v) {
  if (knob == "domain") return v.is_number() ? json("fixed") : json("auto");
  return v;
}

// The finest candidate: the smallest time-step factor; `fixed` when listed.
json reference_value(const json& n, const std::string& knob) {
  const json values = study_values(n, knob);
  if (knob == "domain") {
    for (const json& v : values)
      if (v.is_number()) return v;
    return values.front();
  }
  json best = values.front();
  for (const json& v : values)
    if (v.get<double>() < best.get<double>()) best = v;
  return best;
}

// The first `k` locations in space-filling order, as offsets from the box centre.
json pilot_points(const Plan& plan, int k) {
  const json& m = plan.normalized["medium"];
  const double cx = m["length"].get<double>() / 2, cy = m["width"].get<double>() / 2;
  std::vector<Point2> points;
  for (const LocationSpec& l : plan.locations) points.push_back({l.x, l.y});
  const std::vector<int> ranks = space_filling_ranks(points);
  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ranks[a] < ranks[b]; });
  json out = json::array();
  for (std::size_t i = 0; i < order.size() && int(i) < k; ++i) {
    const Point2& p = points[order[i]];
    out.push_back({p.x - cx, plan.dimension == 3 ? p.y - cy : 0.0});
  }
  return out;
}

// The bounding cases: smallest and largest R_b on the thinnest and the thickest layer, each once.
std::vector<std::pair<double, double>> bounding_cases(const json& n) {
  const json& rb = n["grid"]["boulder_radius_rm"];
  const json& h = n["grid"]["thickness_rm"];
  auto extremes = [](const json& a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const json& v : a) {
      lo = std::min(lo, v.get<double>());
      hi = std::max(hi, v.get<double>());
    }
    return lo == hi ? std::vector<double>{lo} : std::vector<double>{lo, hi};
  };
  std::vector<std::pair<double, double>> out;
  for (double r : extremes(rb))
    for (double t : extremes(h)) out.push_back({r, t});
  return out;
}

// The knobs neither pinned nor tuned: each runs at its one candidate, whatever is chosen.
json single_candidates(const json& n, const Pilot& pilot) {
  json out = json::object();
  for (const std::string& knob : tuned_knobs())
    if (!pilot.pinned.contains(knob) && n["fidelity"]["auto"][knob].size() == 1) out[knob] = n["fidelity"]["auto"][knob][0];
  return out;
}

// A pilot study on the locations its reference ran within the model's validity: where the
// reference itself left it (outside_validity: an overlap past the limit, the walls reached), the
// model does not hold at any fidelity, so the location says nothing of a cheaper one and every
// variant is compared without it. `dropped`: how many.
common::StudyPlan within_validity(const PilotStudy& s, int& dropped) {
  static const std::string outside = protocol::name(protocol::ErrorCode::outside_validity);
  common::StudyPlan p = s.plan;
  const common::StudyVariant& ref = s.plan.reference();
  std::vector<bool> keep(ref.scenes.size(), true);
  dropped = 0;
  for (std::size_t i = 0; i < ref.scenes.size(); ++i) {
    const auto o = s.outcomes.find(ref.scenes[i]);
    if (o != s.outcomes.end() && !o->second.ok && o->second.code == outside) {
      keep[i] = false;
      ++dropped;
    }
  }
  if (dropped == 0) return p;
  for (common::StudyVariant& v : p.variants) {
    if (v.scenes.size() != keep.size()) continue;  // not on the base's locations (the pilot has no such variant)
    std::vector<common::StudyLocation> locations;
    std::vector<std::string> scenes;
    for (std::size_t i = 0; i < keep.size(); ++i)
      if (keep[i]) {
        locations.push_back(v.locations[i]);
        scenes.push_back(v.scenes[i]);
      }
    v.locations = std::move(locations);
    v.scenes = std::move(scenes);
  }
  return p;
}

}  // namespace

json reference_settings(const json& normalized, const Pilot& pilot) {
  json out = single_candidates(normalized, pilot);
  for (const std::string& knob : pilot.tuned) out[knob] = campaign_value(knob, reference_value(normalized, knob));
  return out;
}

bool auto_fidelity(const json& normalized) { return normalized["fidelity"].value("mode", "fixed") == "auto"; }

Pilot plan_pilot(const Plan& plan, const json& spec) {
  const json& n = plan.normalized;
  Pilot p;
  p.pinned = json::object();
  const json given = spec.is_object() && spec.contains("fidelity") ? spec["fidelity"] : json::object();
  for (const std::string& knob : tuned_knobs()) {
    if (given.contains(knob)) p.pinned[knob] = given[knob];
    else if (n["fidelity"]["auto"][knob].size() > 1) p.tuned.push_back(knob);
  }
  json base_fidelity = scene_fidelity(n["fidelity"]);
  json axes = json::object(), reference = json::object();
  for (const std::string& knob : p.tuned) {
    axes[knob] = study_values(n, knob);
    reference[knob] = reference_value(n, knob);
  }
  base_fidelity.update(single_candidates(n, p));
  const json points = pilot_points(plan, n["fidelity"]["auto"]["locations"].get<int>());
  for (const auto& [rb, h] : bounding_cases(n)) {
    json base = {{"dimension", n["dimension"]},
                 {"medium", n["medium"]},
                 {"contact", n["contact"]},
                 {"boulder", n["boulder"]},
                 {"boulder_radius_rm", rb},
                 {"thickness_rm", h},
                 {"locations", {{"points", points}}},
                 {"run", n["run"]},
                 {"criteria", n["criteria"]},
                 {"fidelity", base_fidelity}};
    if (!n["deposition"].empty()) base["deposition"] = n["deposition"];
    json study = {{"name", n["name"].get<std::string>() + " pilot: R_b " + fmt(rb) + " R_m, H " + fmt(h) + " R_m"},
                  {"base", base},
                  {"axes", axes},
                  {"reference", reference},
                  {"design", "grid"}};
    p.cases.push_back({rb, h, study});
  }
  return p;
}

std::vector<Violation> pilot_violations(const Plan& plan, const json& spec) {
  const json& n = plan.normalized;
  std::vector<Violation> v;
  if (!auto_fidelity(n)) {
    if (n["fidelity"].contains("auto")) v.push_back({"/fidelity/auto", "only with fidelity.mode auto"});
    return v;
  }
  const Pilot p = plan_pilot(plan, spec);
  if (p.tuned.empty()) {
    v.push_back({"/fidelity/mode",
                 "auto has nothing to tune: time_step_factor and domain are each pinned (written in fidelity) or "
                 "have one candidate in fidelity.auto"});
    return v;
  }
  const double alpha_min = n["fidelity"]["auto"]["alpha_min"].get<double>(),
               alpha_cri = n["criteria"]["alpha_cri"].get<double>();
  if (alpha_min > alpha_cri)
    v.push_back({"/fidelity/auto/alpha_min", fmt(alpha_min) + " is above criteria.alpha_cri " + fmt(alpha_cri) +
                                                 ": the campaign's own verdicts would go unchecked"});
  const int k = n["fidelity"]["auto"]["locations"].get<int>();
  if (std::size_t(k) > plan.locations.size())
    v.push_back({"/fidelity/auto/locations", std::to_string(k) + " pilot locations, more than the campaign's " +
                                                 std::to_string(plan.locations.size())});
  const bool both = std::find(p.tuned.begin(), p.tuned.end(), "domain") != p.tuned.end();
  if (both && !square_box(n))
    v.push_back({"/fidelity/auto/domain",
                 "fixed is compared with auto only on a square box in 3D (length " +
                     fmt(n["medium"]["length"].get<double>()) + " m, width " + fmt(n["medium"]["width"].get<double>()) +
                     " m): pin fidelity.domain or list one candidate"});
  if (!v.empty()) return v;
  std::set<std::pair<std::string, std::string>> seen;
  for (const PilotCase& c : p.cases)
    for (const Violation& sv : common::study_violations(c.study)) {
      // The study's pointer names the knob or field; the campaign's is where its value comes from.
      std::string pointer = "/fidelity/auto";
      const std::string& sp = sv.pointer;
      for (const std::string& knob : tuned_knobs())
        if (sp.rfind("/axes/" + knob, 0) == 0) pointer = "/fidelity/auto/" + knob;
      const std::string message = "pilot case R_b " + fmt(c.radius_rm) + " R_m, H " + fmt(c.thickness_rm) +
                                  " R_m, study field " + sp + ": " + sv.message;
      if (seen.insert({pointer, message}).second) v.push_back({pointer, message});
    }
  return v;
}

json choose_fidelity(const json& normalized, const Pilot& pilot, const std::vector<PilotStudy>& studies) {
  const double tolerance = normalized["fidelity"]["auto"]["tolerance"].get<double>();
  // A campaign stored before alpha_min was a field compares from 0, as it was submitted to.
  const double alpha_min = normalized["fidelity"]["auto"].value("alpha_min", 0.0);
  const double alpha_max = normalized["criteria"]["alpha_max"].get<double>();
  // The case verdicts agree where no alpha_cri of [alpha_min, alpha_max] of the study's grid
  // (by 0.01) disagrees; the grid's values are k / 100, so half a step is the slack.
  auto verdicts_agree = [&](const json& verdicts) -> json {
    if (!verdicts["cases"].is_number()) return nullptr;
    for (const json& alpha : verdicts["disagree_alphas"])
      if (alpha.get<double>() >= alpha_min - 0.005) return false;
    return true;
  };
  std::vector<json> reports;
  json evidence = json::array();
  std::vector<bool> used;
  for (std::size_t s = 0; s < studies.size(); ++s) {
    int dropped = 0;
    const common::StudyPlan within = within_validity(studies[s], dropped);
    const int kept = int(within.reference().scenes.size());
    reports.push_back(common::study_report(within, studies[s].outcomes));
    used.push_back(kept > 0);
    evidence.push_back({{"study", studies[s].id},
                        {"radius_rm", pilot.cases[s].radius_rm},
                        {"thickness_rm", pilot.cases[s].thickness_rm},
                        {"locations", kept},
                        {"outside_validity", dropped},
                        {"used", kept > 0}});
  }
  const json single = single_candidates(normalized, pilot);
  auto settings_of = [&](const json& variant) {
    json out = single;
    for (const std::string& knob : pilot.tuned) out[knob] = campaign_value(knob, variant["settings"][knob]);
    return out;
  };
  json candidates = json::array();
  std::size_t best = 0;
  bool have_best = false, reference_done = true;
  double reference_cost = 0;
  const json& ref_variants = reports.empty() ? json::array() : reports.front()["variants"];
  for (std::size_t k = 0; k < ref_variants.size(); ++k) {
    const json& head = ref_variants[k];
    if (head["same_as_reference"].get<bool>() && head["id"] != "reference") continue;  // the reference again
    json c = {{"id", head["id"]}, {"settings", settings_of(head)}, {"reasons", json::array()}, {"cases", json::array()}};
    double cost = 0;
    for (std::size_t s = 0; s < reports.size(); ++s) {
      if (!used[s]) continue;
      const json& v = reports[s]["variants"][k];
      const json& e = v["errors"].is_object() ? v["errors"]["max_f_boul"]["of_mean"] : json(nullptr);
      const json agree = verdicts_agree(v["verdicts"]);
      const double steps = v["cost"]["particle_steps"].get<double>();
      cost += steps;
      const std::string where = "R_b " + fmt(pilot.cases[s].radius_rm) + " R_m, H " + fmt(pilot.cases[s].thickness_rm) + " R_m";
      c["cases"].push_back({{"study", studies[s].id},
                            {"radius_rm", pilot.cases[s].radius_rm},
                            {"thickness_rm", pilot.cases[s].thickness_rm},
                            {"status", v["status"]},
                            {"max_f_boul_error", e},
                            {"verdicts_agree", agree},
                            {"disagree_alphas", v["verdicts"]["disagree_alphas"]},
                            {"particle_steps", steps}});
      if (v["status"] != "done") {
        c["reasons"].push_back(where + ": " + v["status"].get<std::string>() +
                               (v["failure"].is_object() ? " (" + v["failure"]["code"].get<std::string>() + ")" : ""));
        if (head["id"] == "reference") reference_done = false;
        continue;
      }
      if (!e.is_number()) c["reasons"].push_back(where + ": mean max F_boul not comparable");
      else if (e.get<double>() > tolerance)
        c["reasons"].push_back(where + ": mean max F_boul off by " + fmt(100 * e.get<double>()) + " % (tolerance " +
                               fmt(100 * tolerance) + " %)");
      if (agree != json(true))
        c["reasons"].push_back(where + ": case verdict differs from the reference's at some alpha_cri of [" +
                               fmt(alpha_min) + ", " + fmt(alpha_max) + "]");
    }
    c["particle_steps"] = cost;
    if (head["id"] == "reference") reference_cost = cost;
    c["accepted"] = c["reasons"].empty();
    candidates.push_back(c);
    if (c["accepted"].get<bool>() && (!have_best || cost < candidates[best]["particle_steps"].get<double>())) {
      best = candidates.size() - 1;
      have_best = true;
    }
  }
  for (json& c : candidates)
    c["cost_ratio"] = reference_cost > 0 ? json(c["particle_steps"].get<double>() / reference_cost) : json(nullptr);
  json out = {{"mode", "auto"},
              {"tuned", pilot.tuned},
              {"pinned", pilot.pinned},
              {"tolerance", tolerance},
              {"alpha_range", {alpha_min, alpha_max}},
              {"pilot_cases", evidence},
              {"candidates", candidates}};
  const bool any_used = std::find(used.begin(), used.end(), true) != used.end();
  if (!any_used) {
    out["basis"] = "reference";
    out["candidate"] = "reference";
    out["settings"] = reference_settings(normalized, pilot);
    out["reason"] = "no pilot location ran within the model's validity at the reference: no evidence, the campaign "
                    "runs at the reference";
    return out;
  }
  std::size_t ref = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i]["id"] == "reference") ref = i;
  if (!reference_done || !have_best) {
    out["basis"] = "reference";
    out["candidate"] = "reference";
    out["settings"] = candidates.empty() ? json::object() : candidates[ref]["settings"];
    out["reason"] = !reference_done ? "the pilot's reference did not finish on every case (see its reasons): the "
                                      "campaign runs at the reference, the finest candidates"
                                    : "no candidate was accepted: the campaign runs at the reference";
    return out;
  }
  out["basis"] = "pilot";
  out["candidate"] = candidates[best]["id"];
  out["settings"] = candidates[best]["settings"];
  out["reason"] = best == ref ? std::string("no cheaper candidate was within tolerance on every pilot case")
                              : "the cheapest candidate within tolerance on every pilot case: " +
                                    fmt(candidates[best]["cost_ratio"].get<double>()) +
                                    " of the reference's particle-steps over the pilot";
  return out;
}

json chosen_spec(const json& normalized, const json& settings) {
  json n = normalized;
  json& f = n["fidelity"];
  f["mode"] = "fixed";  // the choice made: the jobs run at fixed knobs
  f.erase("auto");
  for (const auto& [knob, value] : settings.items()) f[knob] = value;
  return n;
}

json jobs_spec(const CampaignRow& c) {
  if (!auto_fidelity(c.normalized) || !c.fidelity.is_object() || !c.fidelity.contains("settings")) return c.normalized;
  return chosen_spec(c.normalized, c.fidelity["settings"]);
}

}  // namespace talus::orch
