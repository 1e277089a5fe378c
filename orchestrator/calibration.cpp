// Calibration campaigns (calibration.h): validation, normalization and expansion.
#include "calibration.h"

#include <set>
#include <utility>

#include "common/hash.h"
#include "common/scene_rules.h"
#include "common/schemas.h"
#include "common/triaxial.h"

namespace talus::orch {

namespace {

using common::short_number;

// The blocks a calibration shares with a scene: the calibration schema lists which of the
// scene's fields it takes, the scene schema holds their ranges and defaults.
constexpr const char* kSceneBlocks[] = {"medium", "contact", "triaxial", "fidelity"};

// The spec with every default: the calibration schema's own, then each shared block filled by the
// scene schema and cut to the fields the calibration takes (only called on specs the schema
// accepted).
json normalize(const json& spec) {
  const json& own = common::calibration_schema().document()["properties"];
  const json& scene = common::scene_schema().document()["properties"];
  json n = common::with_defaults(spec, common::calibration_schema().document());
  for (const char* block : kSceneBlocks) {
    const json full = common::with_defaults(n[block], scene[block]);
    json kept = json::object();
    for (const auto& [field, _] : own[block]["properties"].items())
      if (full.contains(field)) kept[field] = full[field];
    n[block] = kept;
  }
  return n;
}

Plan expand(const json& spec) {
  Plan p;
  p.kind = kKindCalibration;
  p.normalized = normalize(spec);
  p.hash = common::hash_text(p.normalized.dump());
  p.dimension = p.normalized["dimension"].get<int>();
  const std::size_t combinations = calibration_combinations(p.normalized);
  for (std::size_t k = 0; k < combinations; ++k) p.cases.push_back({int(k), 0.0, 0.0, ""});
  const json& pressures = p.normalized["confining_pressures"];
  for (std::size_t i = 0; i < pressures.size(); ++i) p.locations.push_back({int(i), 0.0, 0.0, int(i)});
  return p;
}

// Where in the calibration a violation of the scene of (combination, pressure) comes from.
std::string calibration_pointer(const std::string& scene_pointer, const json& n, int k, int pressure) {
  if (scene_pointer == "/triaxial/confining_pressure") return "/confining_pressures/" + std::to_string(pressure);
  if (scene_pointer == "/kind" || scene_pointer == "/name") return "";
  const std::string contact = "/contact/";
  if (scene_pointer.rfind(contact, 0) == 0 && n.contains("search")) {
    const std::string parameter = scene_pointer.substr(contact.size());
    const json& search = n["search"];
    if (search.contains(parameter)) {
      const json value = combination_values(n, k)[parameter];
      for (std::size_t j = 0; j < search[parameter].size(); ++j)
        if (search[parameter][j] == value) return "/search/" + parameter + "/" + std::to_string(j);
    }
  }
  return scene_pointer;  // /medium/..., /contact/..., /triaxial/..., /fidelity/..., /dimension
}

// The first index of a list whose value repeats an earlier one, as violations at `pointer`/i.
template <class Add>
void distinct(const json& list, const std::string& pointer, const char* unit, const Add& add) {
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (list[i] == list[j]) {
        add(pointer + "/" + std::to_string(i), "repeats " + pointer + "/" + std::to_string(j) + " (" +
                                                   short_number(list[i].get<double>()) + unit +
                                                   "): the values must be distinct");
        break;
      }
}

}  // namespace

bool is_calibration(const json& spec) {
  return spec.is_object() && spec.contains("kind") && spec["kind"] == kKindCalibration;
}

std::size_t calibration_combinations(const json& n) {
  std::size_t count = 1;
  if (n.contains("search"))
    for (const auto& [_, values] : n["search"].items()) count *= values.size();
  return count;
}

json combination_values(const json& n, int k) {
  json values = json::object();
  if (!n.contains("search")) return values;
  // Row-major: the last parameter (in name order) varies fastest.
  std::size_t rest = std::size_t(k);
  const json& search = n["search"];
  std::vector<std::string> names;
  for (const auto& [name, _] : search.items()) names.push_back(name);
  for (auto it = names.rbegin(); it != names.rend(); ++it) {
    const json& list = search[*it];
    values[*it] = list[rest % list.size()];
    rest /= list.size();
  }
  return values;
}

json calibration_scene(const json& n, int k, int pressure) {
  json contact = n["contact"];
  const json values = combination_values(n, k);
  for (const auto& [name, value] : values.items()) contact[name] = value;
  json triaxial = n["triaxial"];
  const json& sigma_3 = n["confining_pressures"][std::size_t(pressure)];
  triaxial["confining_pressure"] = sigma_3;
  return {{"name", n["name"].get<std::string>() + " combination " + std::to_string(k) + " sigma_3 " +
                       short_number(sigma_3.get<double>()) + " Pa"},
          {"kind", common::triaxial::kKind},
          {"dimension", n["dimension"]},
          {"medium", n["medium"]},
          {"contact", contact},
          {"triaxial", triaxial},
          {"fidelity", n["fidelity"]}};
}

std::vector<Violation> calibration_violations(const json& spec, const Limits& limits) {
  std::vector<Violation> v = common::calibration_schema().validate(spec);
  if (!v.empty() || !spec.is_object()) return v;
  std::set<std::pair<std::string, std::string>> seen;
  auto add = [&](const std::string& pointer, const std::string& message) {
    if (seen.insert({pointer, message}).second) v.push_back({pointer, message});
  };
  const Plan p = expand(spec);
  const json& n = p.normalized;
  distinct(n["confining_pressures"], "/confining_pressures", " Pa", add);
  if (n.contains("search")) {
    for (const auto& [name, values] : n["search"].items()) distinct(values, "/search/" + name, "", add);
    if (!n.contains("target"))
      add("/search", "a search needs /target: the friction angle its combinations are chosen by");
  }
  if (p.jobs() > limits.max_jobs)
    add("/search", std::to_string(p.cases.size()) + " combinations x " + std::to_string(p.locations.size()) +
                       " confining pressures = " + std::to_string(p.jobs()) + " jobs, more than the limit of " +
                       std::to_string(limits.max_jobs) + " per campaign");
  if (!v.empty()) return v;

  // The engine's checks on every scene the calibration runs, and on the blocks as given (a
  // pinned contact value that the search replaces is still checked, at its own pointer).
  json pinned = n;
  pinned.erase("search");
  for (const LocationSpec& l : p.locations) {
    for (const Violation& sv : common::scene_violations(calibration_scene(pinned, 0, l.index)))
      add(calibration_pointer(sv.pointer, pinned, 0, l.index), sv.message);
    for (const CaseSpec& c : p.cases)
      for (const Violation& sv : common::scene_violations(calibration_scene(n, c.index, l.index)))
        add(calibration_pointer(sv.pointer, n, c.index, l.index), sv.message);
  }
  return v;
}

Plan plan_calibration(const json& spec, const Limits& limits) {
  std::vector<Violation> v = calibration_violations(spec, limits);
  if (!v.empty()) throw InvalidCampaign(std::move(v));
  return expand(spec);
}

}  // namespace talus::orch
