// Critical time step (MODEL.md 3): t_crit = min over bodies and contacts of sqrt(m / k_n) and
// sqrt(I / k_b), from the actual stiffnesses: each body against its stiffest possible partner
// (the largest body of each material present, and each wall).
#pragma once
#include <cstddef>
#include <vector>

#include "body.h"
#include "material.h"
#include "wall.h"

namespace talus {

struct CriticalStep {
  double dt = 0;              // [s]
  std::size_t body = 0;       // the body that sets it
  bool rotational = false;    // set by sqrt(I / k_b) rather than sqrt(m / k_n)
  double stiffness = 0;       // the k_n (or k_b) of the worst pair
};

CriticalStep critical_step(const Bodies& bodies, const std::vector<Wall>& walls,
                           const std::vector<Material>& materials);

}  // namespace talus
