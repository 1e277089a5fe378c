// Sample preparation (MODEL.md 5.1): a loose random cloud of non-overlapping grains settles
// under gravity with phi = 10 deg and no rolling resistance (Newton damping speeds it up), is cut
// to the requested thickness H and settles again.
//
// Settled means: the grains' mean out-of-balance force |F_contact + m g| has fallen below
// settle_ratio (default 0.02) of their mean weight, checked every 0.01 s of simulated time and
// after at least 0.05 s in each phase; then the residual velocities are zeroed. (Kinetic energy
// is no criterion here: without rolling resistance surface grains may roll for ever.)
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "scenes/medium.h"
#include "vec.h"

namespace talus {

class World;

struct DepositionOptions {
  double thickness = 3;             // target H, the height of the free surface [m]
  // The defaults are those of schemas/scene.schema.json ("deposition"):
  // Newton damping lambda while settling: it takes energy from every accelerating grain and so
  // shortens settling; the sample is at rest when stored, so it leaves no trace in an impact.
  double damping = 0.3;
  // Settled below this mean out-of-balance force per mean weight (README "Settled").
  double settle_ratio = 0.02;
  // Per phase [s] of simulated time; beyond: error. Phases take seconds (README "Performance":
  // 7.95 s simulated for the whole reference bed): 20 s is ample room.
  double max_time = 20;
  double time_step_factor = 0.2;
  int threads = 0;
  std::function<void(const std::string& phase, double t)> progress;
};

struct Sample {
  Medium medium;
  double target = 0;      // requested H
  double height = 0;      // measured free-surface height
  std::vector<Vec3> x;
  std::vector<double> r;
  double porosity = 0, bulk_density = 0, coordination = 0;  // porosity: interior_porosity
  double settle_time = 0;     // simulated time of both phases [s]
  std::uint64_t steps = 0;
  std::string criterion;      // how "settled" was decided

  std::size_t size() const { return x.size(); }
};

Sample deposit(const Medium& medium, const DepositionOptions& options);

// The grains of a sample, plus the walls of its box, into a world (grains first).
void add_sample(World& world, const Sample& sample, std::uint16_t material);

// Porosity of the interior (2 r_max away from walls, bottom and surface), on a grid of points;
// 2D: the void fraction of the plane y = 0.
double interior_porosity(const Medium& medium, double height, const std::vector<Vec3>& x,
                         const std::vector<double>& r);

// Height of the free surface: the mean over columns of width 2 R_m of the highest grain top.
double surface_height(const Medium& medium, const std::vector<Vec3>& x, const std::vector<double>& r);

}  // namespace talus
