// A planned scene through the engine's parser (runnable.h).
#include "runnable.h"

#include "scene.h"
#include "target.h"

namespace talus::fuzz {

void require_runnable(const nlohmann::json& scene, const std::string& what) {
  try {
    app::parse_scene(scene);
  } catch (const app::InvalidScene& e) {
    fail(what + ": the engine refuses its scene: " + common::violations_text(e.violations()) + "\nscene: " +
         scene.dump());
  } catch (const std::exception& e) {
    fail(what + ": parse_scene threw " + e.what());
  }
}

}  // namespace talus::fuzz
