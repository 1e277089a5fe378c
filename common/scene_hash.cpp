#include "common/scene_hash.h"

#include "common/hash.h"
#include "common/json_schema.h"
#include "common/schemas.h"

namespace talus::common {

std::string scene_hash(const nlohmann::json& scene) {
  nlohmann::json unnamed = scene;
  if (unnamed.is_object()) unnamed.erase("name");
  return hash_text(with_defaults(unnamed, scene_schema().document()).dump());
}

}  // namespace talus::common
