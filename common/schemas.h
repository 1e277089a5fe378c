// The JSON Schemas of schemas/, compiled in (common/CMakeLists.txt): the scene (one run of
// talus-engine), the campaign spec and the calibration (talusd), and one per worker message type.
#pragma once
#include <string>

#include "common/json_schema.h"

namespace talus::common {

const JsonSchema& scene_schema();
const JsonSchema& campaign_schema();
const JsonSchema& study_schema();  // schemas/study.schema.json: a fidelity study
const JsonSchema& calibration_schema();  // schemas/calibration.schema.json: triaxial tests of a contact law
// nullptr for an unknown message type.
const JsonSchema* message_schema(const std::string& type);

}  // namespace talus::common
