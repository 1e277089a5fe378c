// The granular medium of a sample (MODEL.md 1): radii drawn uniformly in
// [R_m (1 - s), R_m (1 + s)] from a seeded generator, in an L x W box (2D: y = 0, width unused).
#pragma once
#include <cstdint>
#include <random>

namespace talus {

struct Medium {
  int dimension = 3;
  double mean_radius = 0.2;         // R_m [m]
  double radius_spread = 1.0 / 3;   // s
  double length = 20, width = 20;   // L, W [m]
  double density = 2700;            // rho_g [kg/m3]
  std::uint64_t seed = 1;

  double min_radius() const { return mean_radius * (1 - radius_spread); }
  double max_radius() const { return mean_radius * (1 + radius_spread); }
  // E[r^2] and E[r^3] of the uniform radius law.
  double mean_r2() const;
  double mean_r3() const;
};

// The seeded radius law; one generator per sample, draws in a fixed order.
class RadiusLaw {
 public:
  explicit RadiusLaw(const Medium& m)
      : rng_(m.seed), law_(m.min_radius(), m.max_radius()) {}
  double operator()() { return law_(rng_); }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> law_;
};

}  // namespace talus
