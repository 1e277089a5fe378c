// Sample preparation (MODEL.md 5.1): a loose random cloud of non-overlapping grains settles
// under gravity with phi = 10 deg and no rolling resistance (Newton damping speeds it up). Then,
// by `method`: `cut` deposits more than H, cuts the layer at the level that puts its free
// surface at H and settles again; `count` deposits exactly the grains that fill H at the
// expected solid fraction (common/grain_count.h) and stops there (the H obtained is reported).
//
// Settled means: the grains' mean out-of-balance force |F_contact + m g| has fallen below
// settle_ratio (default 0.02) of their mean weight, checked every 0.01 s of simulated time and
// after at least 0.05 s in each phase; then the residual velocities are zeroed. (Kinetic energy
// is no criterion here: without rolling resistance surface grains may roll for ever.)
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "material.h"
#include "scenes/bed_quality.h"
#include "scenes/medium.h"
#include "vec.h"

namespace talus {

class World;

// How the layer is brought to H (schemas/scene.schema.json deposition.method).
enum class DepositionMethod : std::uint8_t { cut, count };
const char* method_name(DepositionMethod m);

struct DepositionOptions {
  double thickness = 3;             // target H, the height of the free surface [m]
  DepositionMethod method = DepositionMethod::cut;
  // The defaults are those of schemas/scene.schema.json ("deposition"):
  // Newton damping lambda while settling: it takes energy from every accelerating grain and so
  // shortens settling; the sample is at rest when stored, so it leaves no trace in an impact.
  double damping = 0.3;
  // Local friction angle phi while settling (MODEL.md 5.1: 10 deg). Lower is the compaction
  // option: grains that slide more easily pack denser (README "The bed": the porosity it gives).
  double friction_deg = Material::deposition().friction_deg;
  // Settled below this mean out-of-balance force per mean weight (README "Settled").
  double settle_ratio = 0.02;
  // Per phase [s] of simulated time; beyond: error. Phases take seconds (README "Performance":
  // 7.95 s simulated for the whole reference bed): 20 s is ample room.
  double max_time = 20;
  // The settling's own step (README "The bed": 0.4 gives the bed 0.2 gave, within the seed-to-seed
  // spread, in 0.45 of the steps).
  double time_step_factor = 0.4;
  int threads = 0;
  std::function<void(const std::string& phase, double t)> progress;
};

struct Sample {
  Medium medium;
  DepositionMethod method = DepositionMethod::cut;
  double target = 0;      // requested H
  double height = 0;      // measured free-surface height
  std::vector<Vec3> x;
  std::vector<double> r;
  double porosity = 0, bulk_density = 0, coordination = 0;  // porosity: interior_porosity
  double settle_time = 0;     // simulated time of both phases [s]
  std::uint64_t steps = 0;
  std::string criterion;      // how "settled" was decided
  BedQuality quality;         // of x, r (bed_quality.h): computed when prepared and when loaded
  // A crop's (auto_domain.h crop; empty for a prepared sample, never cached): 1 for each grain
  // of the band along the walls that stays fixed, and the band's width [m].
  std::vector<std::uint8_t> fixed;
  double fixed_band = 0;

  std::size_t size() const { return x.size(); }
};

Sample deposit(const Medium& medium, const DepositionOptions& options);

// The grains of a sample, plus the walls of its box, into a world (grains first).
void add_sample(World& world, const Sample& sample, std::uint16_t material);

// Height of the free surface: the mean over columns of width 2 R_m of the highest grain top.
double surface_height(const Medium& medium, const std::vector<Vec3>& x, const std::vector<double>& r);

}  // namespace talus
