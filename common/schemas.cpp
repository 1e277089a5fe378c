#include "common/schemas.h"

#include <map>
#include <memory>

#include "message_schemas.h"  // generated from schemas/messages/ by common/CMakeLists.txt
#include "talus_schemas.h"    // generated from schemas/ by common/CMakeLists.txt

namespace talus::common {

const JsonSchema& scene_schema() {
  static const JsonSchema schema(schemas::kScene);
  return schema;
}

const JsonSchema& campaign_schema() {
  static const JsonSchema schema(schemas::kCampaign);
  return schema;
}

const JsonSchema& study_schema() {
  static const JsonSchema schema(schemas::kStudy);
  return schema;
}

const JsonSchema& calibration_schema() {
  static const JsonSchema schema(schemas::kCalibration);
  return schema;
}

const JsonSchema* message_schema(const std::string& type) {
  static const auto table = [] {
    std::map<std::string, std::unique_ptr<JsonSchema>> m;
    for (const auto& t : schemas::messages::kTexts) m.emplace(t.name, std::make_unique<JsonSchema>(t.text));
    return m;
  }();
  auto it = table.find(type);
  return it == table.end() ? nullptr : it->second.get();
}

}  // namespace talus::common
