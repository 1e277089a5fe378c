// Rigid planar walls (MODEL.md 1): infinite mass. The walls of an impact never move; a triaxial
// test's walls translate at the velocity its servo or its press gives them (MODEL.md 5.8).
#pragma once
#include <cstdint>
#include <string>

#include "vec.h"

namespace talus {

struct Wall {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // unit, pointing into the domain
  std::uint16_t material = 0;
  bool moments = false;  // carries rolling and twisting moments (off by default, MODEL.md 2)
  std::string name;
  Vec3 velocity = Vec3::Zero();  // translation per second, set between steps (World::set_wall_velocity)

  double distance(const Vec3& x) const { return (x - point).dot(normal); }
};

}  // namespace talus
