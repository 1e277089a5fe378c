// A study's base case at given knob settings (schemas/study.schema.json): its impact locations
// and the impact scene (schemas/scene.schema.json) of each. `base` is the normalized study's
// `base` (defaults filled in); `settings` an object {knob: value} of the knobs that differ from
// the base's own setting (a knob left out keeps the base's).
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace talus::common {

// An impact location as an offset from the box centre [m] (dy = 0 in 2D); `index` is its place in
// the base's list for that dimension (3D grid: iy * a + ix).
struct StudyLocation {
  int index = 0;
  double dx = 0, dy = 0;
};

// Same place (offsets within a nanometre).
bool same_place(const StudyLocation& a, const StudyLocation& b);

// The base's locations in a dimension: the grid (area, per_side) or the explicit points.
std::vector<StudyLocation> base_locations(const nlohmann::json& base, int dimension);

// Indices into `all` in space-filling order: the location nearest the centre, then each time the
// one farthest from those already chosen (ties: the lower index).
std::vector<std::size_t> space_filling_order(const std::vector<StudyLocation>& all);

// The subset a `locations` knob value selects ({"every": k}, {"first": n}; null: all), in the
// base's order. {"first": n} with n beyond the count selects them all.
std::vector<StudyLocation> select_locations(const std::vector<StudyLocation>& all,
                                            const nlohmann::json& selection);

// The dimension the settings run in.
int settings_dimension(const nlohmann::json& base, const nlohmann::json& settings);

// The locations of a variant.
std::vector<StudyLocation> variant_locations(const nlohmann::json& base, const nlohmann::json& settings);

// The impact scene of one location of a variant. No name: identical physics gives identical
// scenes, whichever variant asks for them (their content hash is what is shared). Its
// `deposition` is the base's with the deposition_method knob's method (left out when empty);
// the seed knob sets medium.seed.
nlohmann::json variant_scene(const nlohmann::json& base, const nlohmann::json& settings,
                             const StudyLocation& location);

}  // namespace talus::common
