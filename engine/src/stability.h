// A method must fail loudly where it fails (MODEL.md 3): blow-ups stop the run with `unstable`.
#pragma once
#include <stdexcept>
#include <string>

namespace talus {

// Thrown by the step loop (NaN/Inf, runaway speed, excessive overlap) and by EnergyGuard.
class Unstable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  static constexpr const char* code = "unstable";
};

class World;

// Energy balance check (MODEL.md 4): |E_t - E_t0| relative to a scale (e.g. the boulder's
// initial kinetic energy) must stay within a tolerance, else Unstable.
class EnergyGuard {
 public:
  EnergyGuard(const World& world, double scale, double tolerance);
  // Returns the current drift (relative to the scale); throws Unstable beyond the tolerance.
  double check(const World& world);
  double worst() const { return worst_; }

 private:
  double e0_, scale_, tolerance_, worst_ = 0;
};

}  // namespace talus
