// The validity limits of the impact model (MODEL.md 2, 5.2): what a run may break while its
// numerics are sound. Not instability (common/protocol.h `unstable`: NaN/Inf, runaway speed,
// energy drift): the same run at a smaller step breaks them the same way. Named once here for
// the engine, which detects them, and talusd, which counts them on the diagram.
//
//  - kOverlap: a contact's overlap beyond the smaller radius (the engine's Settings::max_overlap):
//    the contact law no longer describes two grains pressed together. The run ends with
//    protocol::ErrorCode::outside_validity and a message made by outside_validity_message().
//  - kLateralWalls: the lateral boundary check of MODEL.md 5.2 fails, (L / H) t_a <= T_imp (or
//    t_a or T_imp was not measured, so it cannot pass): the wave reflected by the side walls may
//    be felt during the impact. The run is done; its metrics carry the flag:
//
//      "validity": {"ok": false, "flags": [{"name": "lateral_walls", "reason": "..."}]}
//
//    ok is true exactly when flags is empty.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace talus::common {

inline constexpr const char* kOverlap = "overlap";
inline constexpr const char* kLateralWalls = "lateral_walls";

// Every limit, in report order (the diagram counts each, the CSV has a column for each).
const std::vector<std::string>& validity_limits();

struct ValidityFlag {
  std::string name;    // one of validity_limits()
  std::string reason;  // what was measured against the limit
};

// {"ok": flags.empty(), "flags": [{"name", "reason"}...]}
nlohmann::json validity_json(const std::vector<ValidityFlag>& flags);

// The flags of a done run's stored metrics: metrics.validity.flags; for a result stored before
// that field existed, `lateral_ok: false` reads as kLateralWalls. Empty for anything else.
std::vector<ValidityFlag> validity_flags(const nlohmann::json& metrics);

// The message of an outside_validity error: "outside validity (LIMIT): DETAIL".
std::string outside_validity_message(const std::string& limit, const std::string& detail);
// The limit such a message names; nullopt when it is not of that form.
std::optional<std::string> exceeded_limit(const std::string& message);

}  // namespace talus::common
