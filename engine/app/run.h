// `talus-engine run SCENE.json`: one scene from a file (schemas/scene.schema.json).
//   impact:     DIR/metrics.json (metrics + run info) and DIR/series.csv
//   deposition: DIR/sample.json (the sample summary)
//   collision:  DIR/collision.json, and t_c measured / analytic on stdout
// Progress goes to stderr. Exit codes: 0 ok, 2 invalid scene (every violation printed),
// 3 unstable, 4 outside the model's validity, 1 internal error, 130 interrupted (SIGINT /
// SIGTERM): common/protocol.h exit_status.
#pragma once
#include <optional>
#include <string>

#include "defaults.h"

namespace talus::app {

struct RunOptions {
  std::string scene;                 // path of the scene file
  std::string out = ".";             // output directory (created)
  std::string cache = kDefaultCacheDir;   // sample cache directory
  int threads = 0;                   // > 0: overrides run.threads
  double duration = 0;               // > 0: overrides run.duration
  std::optional<double> skin_lifetime_steps;  // overrides the engine's fast bodies' margins (impact)
};

int run_scene_file(const RunOptions& options);

}  // namespace talus::app
