// Placing a sphere of radius R above (x, y) with its lowest point just touching the highest
// grain beneath it, with no overlap (MODEL.md 5.2).
#pragma once
#include "body.h"

namespace talus {

// Height of the centre; `floor` when no grain lies beneath (the bottom wall).
inline double touching_height(const Bodies& B, std::size_t n_grains, double x, double y, double R,
                              bool planar, double clearance = 0) {
  double z = R;
  for (std::size_t i = 0; i < n_grains; ++i) {
    const double dx = B.x[i].x() - x, dy = planar ? 0.0 : B.x[i].y() - y;
    const double reach = R + B.r[i];
    const double h2 = reach * reach - dx * dx - dy * dy;
    if (h2 > 0) z = std::max(z, B.x[i].z() + std::sqrt(h2));
  }
  return z + clearance;
}

}  // namespace talus
