// Internal to the cost-error chart's files (study_chart*.cpp, chart_*.cpp): reading the report's
// and the chart's JSON without exceptions, and the names and numbers they share. Not an API.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace talus::api::chart_detail {

using json = nlohmann::json;

inline constexpr const char* kEnergyDrift = "energy_drift";
inline constexpr double kEmptyFloor = 1e-6;  // the floor when no y is positive

// `key` of an object, or nullptr.
inline const json* field(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

inline std::string text(const json& j, const char* key) {
  const json* f = field(j, key);
  return f && f->is_string() ? f->get<std::string>() : std::string();
}

inline std::optional<double> number(const json& j, const char* key) {
  const json* f = field(j, key);
  if (!f || !f->is_number()) return std::nullopt;
  return f->get<double>();
}

// A finite number `key`, else `fallback`.
inline double number_or(const json& j, const char* key, double fallback) {
  const auto n = number(j, key);
  return n && std::isfinite(*n) ? *n : fallback;
}

inline json get_or_null(const json& j, const char* key) {
  const json* f = field(j, key);
  return f ? *f : json(nullptr);
}

inline bool flag(const json& j, const char* key) { return get_or_null(j, key) == true; }

// The array `key` of an object, or an empty one.
inline const json& list(const json& j, const char* key) {
  static const json empty = json::array();
  const json* l = field(j, key);
  return l && l->is_array() ? *l : empty;
}

inline std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Whether any of a chart's points is drawn at the floor (its y exactly 0).
inline bool any_at_floor(const json& points) {
  return std::any_of(points.begin(), points.end(), [](const json& p) { return flag(p, "at_floor"); });
}

}  // namespace talus::api::chart_detail
