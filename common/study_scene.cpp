#include "common/study_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace talus::common {

using nlohmann::json;

bool same_place(const StudyLocation& a, const StudyLocation& b) {
  constexpr double kSamePlace = 1e-9;  // [m]: offsets computed two ways agree far better than this
  return std::abs(a.dx - b.dx) <= kSamePlace && std::abs(a.dy - b.dy) <= kSamePlace;
}

std::vector<StudyLocation> base_locations(const json& base, int dimension) {
  const json& l = base["locations"];
  std::vector<StudyLocation> out;
  if (l.contains("points")) {
    int i = 0;
    for (const json& p : l["points"]) {
      out.push_back({i++, p[0].get<double>(), dimension == 3 ? p[1].get<double>() : 0.0});
    }
    return out;
  }
  const double area = l["area"].get<double>();
  const int a = l["per_side"].get<int>();
  auto offset = [&](int i) { return a == 1 ? 0.0 : -area / 2 + area * double(i) / double(a - 1); };
  if (dimension == 2) {
    for (int i = 0; i < a; ++i) out.push_back({i, offset(i), 0.0});
  } else {
    for (int iy = 0; iy < a; ++iy)
      for (int ix = 0; ix < a; ++ix) out.push_back({iy * a + ix, offset(ix), offset(iy)});
  }
  return out;
}

std::vector<std::size_t> space_filling_order(const std::vector<StudyLocation>& all) {
  const std::size_t n = all.size();
  std::vector<std::size_t> order;
  if (n == 0) return order;
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());  // to the chosen ones
  std::vector<bool> chosen(n, false);
  auto choose = [&](std::size_t k) {
    chosen[k] = true;
    order.push_back(k);
    for (std::size_t i = 0; i < n; ++i)
      nearest[i] = std::min(nearest[i], std::hypot(all[i].dx - all[k].dx, all[i].dy - all[k].dy));
  };
  std::size_t first = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (std::hypot(all[i].dx, all[i].dy) < std::hypot(all[first].dx, all[first].dy)) first = i;
  choose(first);
  while (order.size() < n) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i)
      if (!chosen[i] && (best == n || nearest[i] > nearest[best])) best = i;
    choose(best);
  }
  return order;
}

std::vector<StudyLocation> select_locations(const std::vector<StudyLocation>& all, const json& selection) {
  if (!selection.is_object()) return all;
  std::vector<StudyLocation> out;
  if (selection.contains("every")) {
    const auto k = selection["every"].get<std::size_t>();
    for (std::size_t i = 0; i < all.size(); i += k) out.push_back(all[i]);
    return out;
  }
  const auto n = selection["first"].get<std::size_t>();
  std::vector<std::size_t> order = space_filling_order(all);
  if (order.size() > n) order.resize(n);
  std::sort(order.begin(), order.end());
  for (std::size_t i : order) out.push_back(all[i]);
  return out;
}

int settings_dimension(const json& base, const json& settings) {
  return settings.contains("dimension") ? settings["dimension"].get<int>() : base["dimension"].get<int>();
}

std::vector<StudyLocation> variant_locations(const json& base, const json& settings) {
  const auto all = base_locations(base, settings_dimension(base, settings));
  return select_locations(all, settings.contains("locations") ? settings["locations"] : json());
}

json variant_scene(const json& base, const json& s, const StudyLocation& location) {
  const int dimension = settings_dimension(base, s);
  json medium = base["medium"], contact = base["contact"], run = base["run"], fidelity = base["fidelity"];
  // Coarse-graining keeps R_b and H in metres: their ratios to R_m follow R_m.
  double radius_rm = base["boulder_radius_rm"].get<double>(), thickness_rm = base["thickness_rm"].get<double>();
  if (s.contains("mean_radius")) {
    const double rm0 = medium["mean_radius"].get<double>(), rm = s["mean_radius"].get<double>();
    if (rm != rm0) {
      radius_rm = radius_rm * rm0 / rm;
      thickness_rm = thickness_rm * rm0 / rm;
      medium["mean_radius"] = rm;
    }
  }
  medium["thickness_rm"] = thickness_rm;
  if (s.contains("domain")) {
    const json& d = s["domain"];
    if (d.is_number()) {
      // The base's own value when the same number (20 and 20.0 are one box, one sample key).
      if (medium["length"] != d) medium["length"] = d;
      if (medium["width"] != d) medium["width"] = d;
      fidelity["domain"] = "fixed";
    } else {
      fidelity["domain"] = "auto";
      if (d.is_object()) fidelity["domain_margin"] = d["margin"];
    }
  }
  if (fidelity["domain"] == "fixed") fidelity.erase("domain_margin");  // unused: same scene for any margin
  if (s.contains("early_stop")) fidelity["early_stop"] = s["early_stop"];
  if (s.contains("time_step_factor")) fidelity["time_step_factor"] = s["time_step_factor"];
  if (s.contains("series_interval")) run["series_interval"] = s["series_interval"];
  if (s.contains("rolling_resistance") && !s["rolling_resistance"].get<bool>()) {
    contact["rolling_stiffness"] = 0.0;
    contact["rolling_limit"] = 0.0;
  }
  // The sample: the base's deposition options, the method and the medium's seed from the knobs.
  json deposition = base.contains("deposition") ? base["deposition"] : json::object();
  if (s.contains("deposition_method")) deposition["method"] = s["deposition_method"];
  if (s.contains("seed")) medium["seed"] = s["seed"];
  json boulder = base["boulder"];
  boulder["radius_rm"] = radius_rm;
  boulder["x"] = medium["length"].get<double>() / 2 + location.dx;
  if (dimension == 3) boulder["y"] = medium["width"].get<double>() / 2 + location.dy;
  if (dimension == 2) medium.erase("width");
  json scene = {{"kind", "impact"},
                {"dimension", dimension},
                {"medium", medium},
                {"contact", contact},
                {"boulder", boulder},
                {"run", run},
                {"criteria",
                 {{"alpha_cri", base["criteria"]["alpha_cri"]},
                  {"alpha_max", base["criteria"]["alpha_max"]},
                  {"window", base["criteria"]["window"]}}},
                {"fidelity", fidelity}};
  if (!deposition.empty()) scene["deposition"] = deposition;  // none: the scenes of before
  return scene;
}

}  // namespace talus::common
