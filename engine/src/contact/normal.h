// Normal sub-model: linear repulsive spring, F_n = k_n u_n while u_n > 0 (MODEL.md 2).
#pragma once

namespace talus {

inline double normal_force(double kn, double un) { return un > 0 ? kn * un : 0.0; }

}  // namespace talus
