// The content hash of an impact scene (schemas/scene.schema.json): what names a run's physics, so
// that the same physics asked twice (two study variants, a study and a campaign) is run once.
// The scene's defaults are filled in first and its `name` left out: a scene spelled with or
// without a default, or named after its campaign, hashes the same.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace talus::common {

// 16 hex digits (FNV-1a of the normalized scene's dump, common/hash.h).
std::string scene_hash(const nlohmann::json& scene);

}  // namespace talus::common
