// A method must fail loudly where it fails (MODEL.md 3): blow-ups stop the run with `unstable`.
// The step loop guards each step (world.cpp); EnergyGuard guards the energy balance (MODEL.md 4).
// An overlap beyond the smaller radius at a sound step is no blow-up but the model's validity
// limit (validity.h, OutsideValidity).
#pragma once
#include <stdexcept>
#include <string>

namespace talus {

// Thrown by the step loop (NaN/Inf, runaway speed, excessive overlap at a step beyond the
// critical one) and by EnergyGuard.
class Unstable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  static constexpr const char* code = "unstable";
};

class World;
struct Energy;

// Energy balance check (MODEL.md 4): |E_t - E_t0| relative to a scale (e.g. the boulder's
// initial kinetic energy) must stay within a tolerance, else Unstable. E_t0 is the world's total
// energy when the guard is made. The message names the time the energies refer to (the forces'
// time, one step before world.time()), the drift and the tolerance in %, the scale by
// `scale_name`, then `context` in parentheses when given:
//   unstable at t = T s: energy balance drift D % of SCALE_NAME exceeds the tolerance TOL % (CONTEXT)
class EnergyGuard {
 public:
  EnergyGuard(const World& world, double scale, double tolerance,
              std::string scale_name = "the energy scale", std::string context = "");
  // Returns the current drift (relative to the scale); throws Unstable beyond the tolerance.
  double check(const World& world);
  // The same on an energy already measured on `world` (saves measuring it twice).
  double check(const World& world, const Energy& now);
  double worst() const { return worst_; }

 private:
  double e0_, scale_, tolerance_, worst_ = 0;
  std::string scale_name_, context_;
};

}  // namespace talus
