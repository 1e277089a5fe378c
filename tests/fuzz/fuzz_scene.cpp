// Fuzz target: a scene file (schemas/scene.schema.json) as both sides read it: the strict JSON
// reader, then talusd's checks on plain JSON (common::scene_violations) and the engine's parser
// (app::parse_scene, whose refusal is InvalidScene). The two must agree: a scene without
// violations is parsed, one with violations is refused with the same ones. Never another
// exception, never a crash.
#include "common/scene_rules.h"
#include "scene.h"
#include "target.h"

using namespace talus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto scene = fuzz::json_input(fuzz::as_text(data, size));
  if (!scene) return 0;
  const auto violations = fuzz::checked("scene_violations", [&] { return common::scene_violations(*scene); });
  try {
    app::parse_scene(*scene);
  } catch (const app::InvalidScene& e) {
    if (violations.empty())
      fuzz::fail("parse_scene refused a scene without violations: " + common::violations_text(e.violations()));
    if (common::violations_text(e.violations()) != common::violations_text(violations))
      fuzz::fail("parse_scene and scene_violations disagree: " + common::violations_text(e.violations()) +
                 " against " + common::violations_text(violations));
    fuzz::count("with violations");
    return 0;
  } catch (const std::exception& e) {
    fuzz::fail(std::string("parse_scene threw ") + e.what());
  }
  if (!violations.empty()) fuzz::fail("parse_scene accepted a scene with violations: " + common::violations_text(violations));
  fuzz::count("parsed");
  return 0;
}
