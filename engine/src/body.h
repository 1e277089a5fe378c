// Bodies (MODEL.md 1): grains and boulders are spheres; stored as arrays for the step loop.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "vec.h"

namespace talus {

enum class Kind : std::uint8_t { grain, boulder };
enum class Motion : std::uint8_t {
  dynamic,    // integrated from forces
  kinematic,  // moves with the velocity and spin it is given; forces are only recorded
  fixed,      // does not move
};

struct Bodies {
  // Kinematic state: positions at full steps, velocities and spins at half steps (leapfrog).
  std::vector<Vec3> x, v, w;
  // Contact force and moment of the last step (gravity excluded).
  std::vector<Vec3> f, t;
  std::vector<double> r, m, inv_m, inv_i;
  std::vector<std::uint16_t> material;
  std::vector<Kind> kind;
  std::vector<Motion> motion;
  // Cumulative plastic work attributed to the body (half of each sphere-sphere contact's,
  // all of each wall contact's): sliding, bending, twisting (MODEL.md 4, E_d).
  std::vector<std::array<double, 3>> dissipated;

  std::size_t size() const { return x.size(); }
  double inertia(std::size_t i) const { return inv_i[i] > 0 ? 1 / inv_i[i] : 0; }
  void push(const Vec3& pos, double radius, double density, std::uint16_t mat, Kind k);
  // A new radius, with the mass and inertia of a sphere of that density.
  void set_radius(std::size_t i, double radius, double density);
  void erase_if(const std::vector<char>& remove);
};

}  // namespace talus
