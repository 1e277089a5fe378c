// Fixed rigid planar walls (MODEL.md 1): infinite mass, never move.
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

  double distance(const Vec3& x) const { return (x - point).dot(normal); }
};

}  // namespace talus
