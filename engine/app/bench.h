// `talus-engine bench`: throughput of the reference impact bed (issue: engine core benchmark).
#pragma once
#include <string>
#include <vector>

#include "defaults.h"
#include "world.h"

namespace talus {

struct BenchOptions {
  std::vector<int> threads{1, 2};
  unsigned steps = 2000;
  double length = 20, height = 3;
  std::string cache = app::kDefaultCacheDir;
  std::string export_dir;  // write the scene for the peers and stop
  double duration = 0.2;   // bench impact: simulated time
  bool twisting = true;    // false: the contact law without its twisting moment, as LIGGGHTS has it
  bool moments = true;     // false: no rolling or twisting moment (spring and Coulomb friction only)
  double time_step_factor = Settings{}.time_step_factor;  // f in dt = f t_crit
  double skin_per_radius = 0;  // Verlet skin / largest grain radius; 0: the engine's default
  double skin_lifetime_steps = Settings{}.skin_lifetime_steps;  // fast bodies' margins (0: none)
  int analysis_pairs = 3;  // bench impact: runs without and with the analyses, alternating (0: none)
};

int run_bench(const BenchOptions& options);
// `bench impact`: the reference scene through run_impact, as a campaign job would run it; then
// the analyses' cost: its wall time with every analysis (energy_propagation, force_chains) at
// its defaults against without, on the machine it names.
int run_bench_impact(const BenchOptions& options);

}  // namespace talus
