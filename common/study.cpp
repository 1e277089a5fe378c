#include "common/study.h"

#include <set>

#include "common/hash.h"
#include "common/scene_hash.h"
#include "common/scene_rules.h"
#include "common/schemas.h"
#include "common/study_knobs.h"

namespace talus::common {

namespace {

using nlohmann::json;
using Sources = std::map<std::string, std::string>;  // knob -> the study pointer of its value

// A variant before its scenes: what it sets and where each setting comes from.
struct Draft {
  StudyVariant variant;
  Sources sources;
};

const json& axes_of(const json& n) { return n["axes"]; }

double base_margin(const json& n) { return n["base"]["fidelity"]["domain_margin"].get<double>(); }

std::string axis_pointer(const std::string& knob, std::size_t i) { return "/axes/" + knob + "/" + std::to_string(i); }

// The reference: each knob from `reference`, else the finest value of its axis, else the base's.
Draft reference_draft(const json& n) {
  Draft d;
  d.variant.id = d.variant.axis = "reference";
  d.variant.pointer = "/reference";
  d.variant.settings = json::object();
  for (const std::string& knob : knob_names()) {
    if (n["reference"].contains(knob)) {
      d.variant.settings[knob] = n["reference"][knob];
      d.sources[knob] = "/reference/" + knob;
    } else if (axes_of(n).contains(knob)) {
      const json& values = axes_of(n)[knob];
      const json best = finest_value(knob, values, base_margin(n));
      if (best.is_null()) continue;
      d.variant.settings[knob] = best;
      for (std::size_t i = 0; i < values.size(); ++i)
        if (values[i] == best) {
          d.sources[knob] = axis_pointer(knob, i);
          break;
        }
    }
  }
  d.variant.value = d.variant.settings;
  return d;
}

// The reference with one knob at one value of its axis.
Draft one_change(const json& n, const Draft& ref, const std::string& knob, std::size_t i) {
  Draft d = ref;
  const json& value = axes_of(n)[knob][i];
  d.variant.id = knob + "=" + knob_value_text(knob, value);
  d.variant.axis = knob;
  d.variant.value = value;
  d.variant.pointer = axis_pointer(knob, i);
  d.variant.settings[knob] = value;
  d.sources[knob] = d.variant.pointer;
  return d;
}

std::vector<Draft> drafts(const json& n) {
  std::vector<Draft> out{reference_draft(n)};
  const Draft ref = out.front();  // a copy: `out` grows
  std::vector<std::string> knobs;
  for (const std::string& k : knob_names())
    if (axes_of(n).contains(k)) knobs.push_back(k);
  if (n["design"] == "one_at_a_time") {
    for (const std::string& k : knobs)
      for (std::size_t i = 0; i < axes_of(n)[k].size(); ++i) out.push_back(one_change(n, ref, k, i));
    return out;
  }
  // grid: every combination, the first axis outermost.
  std::vector<std::size_t> at(knobs.size(), 0);
  while (true) {
    Draft d = ref;
    d.variant.id.clear();
    d.variant.axis = "grid";
    d.variant.pointer = "/axes";
    d.variant.value = json::object();
    for (std::size_t a = 0; a < knobs.size(); ++a) {
      const json& value = axes_of(n)[knobs[a]][at[a]];
      d.variant.id += (a ? " " : "") + knobs[a] + "=" + knob_value_text(knobs[a], value);
      d.variant.value[knobs[a]] = value;
      d.variant.settings[knobs[a]] = value;
      d.sources[knobs[a]] = axis_pointer(knobs[a], at[a]);
    }
    out.push_back(std::move(d));
    std::size_t a = knobs.size();
    while (a > 0 && ++at[a - 1] == axes_of(n)[knobs[a - 1]].size()) at[--a] = 0;
    if (a == 0) break;
  }
  return out;
}

// The scenes of a variant, added to the plan's distinct scenes.
void add_scenes(StudyPlan& plan, StudyVariant& v) {
  const json& base = plan.normalized["base"];
  v.locations = variant_locations(base, v.settings);
  for (const StudyLocation& l : v.locations) {
    json scene = variant_scene(base, v.settings, l);
    const std::string h = scene_hash(scene);
    if (plan.scenes.emplace(h, std::move(scene)).second) plan.runs.push_back(h);
    v.scenes.push_back(h);
  }
  v.same_as_reference = !plan.variants.empty() && v.scenes == plan.variants.front().scenes;
}

StudyPlan expand(const json& normalized, std::vector<Sources>* sources) {
  StudyPlan p;
  p.normalized = normalized;
  // The content hash leaves an empty base.deposition out: a spec hashes as it did before studies
  // had deposition options, and an identical resubmission still finds its live study.
  json hashed = normalized;
  if (hashed["base"].contains("deposition") && hashed["base"]["deposition"].empty()) hashed["base"].erase("deposition");
  p.hash = hash_text(hashed.dump());
  for (Draft& d : drafts(normalized)) {
    add_scenes(p, d.variant);
    p.variants.push_back(std::move(d.variant));
    if (sources) sources->push_back(std::move(d.sources));
  }
  return p;
}

// The dimensions a study runs in.
std::set<int> dimensions(const json& n) {
  std::set<int> d{n["base"]["dimension"].get<int>()};
  if (n["reference"].contains("dimension")) d.insert(n["reference"]["dimension"].get<int>());
  if (axes_of(n).contains("dimension"))
    for (const json& v : axes_of(n)["dimension"]) d.insert(v.get<int>());
  return d;
}

void location_violations(const json& n, std::vector<Violation>& out) {
  const json& l = n["base"]["locations"];
  if (!l.contains("points") && l["per_side"].get<int>() > 1 && !(l["area"].get<double>() > 0))
    out.push_back({"/base/locations/area", "must be > 0 when per_side > 1 (the locations would coincide)"});
  for (int d : dimensions(n)) {
    const auto all = base_locations(n["base"], d);
    if (l.contains("points"))
      for (std::size_t i = 1; i < all.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (same_place(all[i], all[j])) {
            out.push_back({"/base/locations/points/" + std::to_string(i),
                           "coincides with point " + std::to_string(j) + (d == 2 ? " in 2D (same dx)" : "")});
            break;
          }
    auto check = [&](const json& selection, const std::string& pointer) {
      if (selection.contains("first") && selection["first"].get<double>() > double(all.size()))
        out.push_back({pointer, "asks for the first " + std::to_string(selection["first"].get<long long>()) +
                                    " locations of " + std::to_string(all.size()) + " (" + std::to_string(d) + "D)"});
    };
    if (n["reference"].contains("locations")) check(n["reference"]["locations"], "/reference/locations");
    if (axes_of(n).contains("locations"))
      for (std::size_t i = 0; i < axes_of(n)["locations"].size(); ++i)
        check(axes_of(n)["locations"][i], axis_pointer("locations", i));
  }
}

// Where in the study the value behind a scene's field comes from.
std::string study_pointer(const std::string& sp, const StudyVariant& v, const Sources& src, const json& base) {
  auto from = [&](const char* knob, const std::string& fallback) {
    const auto it = src.find(knob);
    return it == src.end() ? fallback : it->second;
  };
  const bool box_knob = v.settings.contains("domain") && v.settings["domain"].is_number();
  const std::string box = box_knob ? from("domain", "") : "";
  if (sp == "/fidelity/time_step_factor") return from("time_step_factor", "/base" + sp);
  if (sp == "/fidelity/early_stop") return from("early_stop", "/base" + sp);
  if (sp == "/fidelity/domain" || sp == "/fidelity/domain_margin") return from("domain", "/base" + sp);
  if (sp == "/run/series_interval") return from("series_interval", "/base" + sp);
  if (sp == "/dimension") return from("dimension", "/base/dimension");
  if (sp == "/medium/mean_radius") return from("mean_radius", "/base" + sp);
  if (sp == "/medium/seed") return from("seed", "/base" + sp);
  if (sp == "/deposition/method") return from("deposition_method", "/base" + sp);
  if (sp == "/medium/thickness_rm") return from("mean_radius", "/base/thickness_rm");
  if (sp == "/boulder/radius_rm") return from("mean_radius", "/base/boulder_radius_rm");
  if (sp == "/medium/length" || sp == "/medium/width") return box_knob ? box : "/base" + sp;
  if (sp == "/boulder/x" || sp == "/boulder/y") {
    if (box_knob) return box;
    return base["locations"].contains("points") ? "/base/locations/points" : "/base/locations/area";
  }
  if (sp == "/medium") return from("mean_radius", box_knob ? box : from("dimension", "/base/medium"));
  if (sp.empty() || sp == "/kind" || sp == "/name") return "";
  return "/base" + sp;
}

// The engine's checks on each variant's first, middle and last locations of a grid (the boulder's
// extreme positions and the layer), or on every location given as points (any of them may be the
// one outside the box: found by the fuzzers), each distinct scene checked once.
void scene_checks(const StudyPlan& p, const std::vector<Sources>& sources, std::vector<Violation>& out) {
  std::map<std::string, std::vector<Violation>> checked;
  std::set<std::pair<std::string, std::string>> seen;
  for (std::size_t k = 0; k < p.variants.size(); ++k) {
    const StudyVariant& v = p.variants[k];
    if (v.scenes.empty()) continue;
    std::vector<std::size_t> probes = {0, v.scenes.size() / 2, v.scenes.size() - 1};
    if (p.normalized["base"]["locations"].contains("points")) {
      probes.resize(v.scenes.size());
      for (std::size_t i = 0; i < probes.size(); ++i) probes[i] = i;
    }
    for (std::size_t i : probes) {
      const std::string& h = v.scenes[i];
      auto it = checked.find(h);
      if (it == checked.end()) it = checked.emplace(h, scene_violations(p.scenes.at(h))).first;
      for (const Violation& sv : it->second) {
        std::string pointer = study_pointer(sv.pointer, v, sources[k], p.normalized["base"]);
        if (pointer == "/base/locations/points") pointer += "/" + std::to_string(v.locations[i].index);
        if (seen.insert({pointer, sv.message}).second)
          out.push_back({pointer, "variant " + v.id + ": " + sv.message});
      }
    }
  }
}

// An axis none of whose values changes the reference's scenes.
void idle_axes(const StudyPlan& p, std::vector<Violation>& out) {
  const json& base = p.normalized["base"];
  const StudyVariant& ref = p.reference();
  for (const std::string& knob : knob_names()) {
    if (!axes_of(p.normalized).contains(knob)) continue;
    bool changes = false;
    for (const json& value : axes_of(p.normalized)[knob]) {
      json settings = ref.settings;
      settings[knob] = value;
      const auto locations = variant_locations(base, settings);
      std::vector<std::string> scenes;
      for (const StudyLocation& l : locations) scenes.push_back(scene_hash(variant_scene(base, settings, l)));
      if (scenes != ref.scenes) changes = true;
    }
    if (!changes)
      out.push_back({"/axes/" + knob, "changes nothing: every value gives the reference's scenes (reference " +
                                          knob + " = " +
                                          knob_value_text(knob, ref.settings.contains(knob) ? ref.settings[knob] : json()) +
                                          ")"});
  }
}

}  // namespace

double study_variant_count(const json& n) {
  const bool grid = n["design"] == "grid";
  double count = grid ? 1 : 0;
  for (const auto& [knob, values] : axes_of(n).items()) count = grid ? count * double(values.size()) : count + double(values.size());
  return 1 + count;
}

std::vector<Violation> study_violations(const json& spec) {
  std::vector<Violation> v = study_schema().validate(spec);
  if (!v.empty() || !spec.is_object()) return v;
  const json n = with_defaults(spec, study_schema().document());
  location_violations(n, v);
  const double count = study_variant_count(n);
  const auto cap = n["max_variants"].get<long long>();
  if (count > double(cap))
    v.push_back({"/axes", short_number(count) + " variants (" + n["design"].get<std::string>() +
                              ", the reference included), more than max_variants = " + std::to_string(cap)});
  if (!v.empty()) return v;
  std::vector<Sources> sources;
  const StudyPlan p = expand(n, &sources);
  idle_axes(p, v);
  scene_checks(p, sources, v);
  return v;
}

StudyPlan plan_study(const json& spec) {
  std::vector<Violation> v = study_violations(spec);
  if (!v.empty()) throw InvalidStudy(std::move(v));
  return expand(with_defaults(spec, study_schema().document()), nullptr);
}

}  // namespace talus::common
