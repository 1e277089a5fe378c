// The validity limits of the impact model: names, flags as JSON, the outside_validity message
// (validity.h).
#include "common/validity.h"

#include <algorithm>

namespace talus::common {

namespace {

constexpr const char* kMessagePrefix = "outside validity (";
constexpr const char* kMessageSuffix = "): ";

// The reason given to a stored result that has lateral_ok but no validity field.
constexpr const char* kLegacyLateralReason =
    "lateral_ok is false: (L / H) t_a > T_imp does not hold, the side walls may be felt";

}  // namespace

const std::vector<std::string>& validity_limits() {
  static const std::vector<std::string> names = {kOverlap, kLateralWalls};
  return names;
}

nlohmann::json validity_json(const std::vector<ValidityFlag>& flags) {
  nlohmann::json list = nlohmann::json::array();
  for (const ValidityFlag& f : flags) list.push_back({{"name", f.name}, {"reason", f.reason}});
  return {{"ok", flags.empty()}, {"flags", list}};
}

std::vector<ValidityFlag> validity_flags(const nlohmann::json& metrics) {
  std::vector<ValidityFlag> out;
  if (!metrics.is_object()) return out;
  const auto v = metrics.find("validity");
  if (v != metrics.end() && v->is_object()) {
    const auto flags = v->find("flags");
    if (flags == v->end() || !flags->is_array()) return out;
    for (const auto& f : *flags)
      if (f.is_object() && f.contains("name") && f["name"].is_string())
        out.push_back({f["name"].get<std::string>(), f.value("reason", std::string())});
    return out;
  }
  const auto lateral = metrics.find("lateral_ok");
  if (lateral != metrics.end() && lateral->is_boolean() && !lateral->get<bool>())
    out.push_back({kLateralWalls, kLegacyLateralReason});
  return out;
}

std::string outside_validity_message(const std::string& limit, const std::string& detail) {
  return kMessagePrefix + limit + kMessageSuffix + detail;
}

std::optional<std::string> exceeded_limit(const std::string& message) {
  const std::string prefix = kMessagePrefix;
  if (message.rfind(prefix, 0) != 0) return std::nullopt;
  const std::size_t end = message.find(kMessageSuffix, prefix.size());
  if (end == std::string::npos) return std::nullopt;
  const std::string limit = message.substr(prefix.size(), end - prefix.size());
  const auto& known = validity_limits();
  if (std::find(known.begin(), known.end(), limit) == known.end()) return std::nullopt;
  return limit;
}

}  // namespace talus::common
