// How many grains a layer holds (MODEL.md 1: radii uniform in [R_m (1 - s), R_m (1 + s)]):
// the estimate deposition sizes its cloud with and the limit a scene is refused beyond.
#pragma once

namespace talus::common {

// Solid fractions of a deposited layer: ~0.6 for poly-disperse spheres in 3D (random packing
// with friction), ~0.8 for the area of in-plane disks in 2D.
inline constexpr double kSolidFraction3d = 0.6;
inline constexpr double kSolidFraction2d = 0.8;

// Scenes whose sample would hold more grains than this are refused: far beyond what a run can
// finish (a 2-core machine steps ~3e6 particle-steps/s) and ~3.5 GB of contact state.
inline constexpr double kMaxGrains = 2e6;

// E[r^2] and E[r^3] of the uniform radius law.
double mean_r2(double mean_radius, double spread);
double mean_r3(double mean_radius, double spread);

// 3D: f3 L W H / (4/3 pi E[r^3]); 2D: f2 L H / (pi E[r^2]) (width unused).
double estimated_grains(int dimension, double length, double width, double thickness, double mean_radius,
                        double spread);

}  // namespace talus::common
