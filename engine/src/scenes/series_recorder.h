// The recorder of an impact run (MODEL.md 5.2, README "Series"): after every step it reads the
// boulder (BoulderReading) and, at the end of each series interval, writes one common::SeriesRow
// with F_boul and F_bott as means over the interval (exact impulse) and the kinematics and
// energies instantaneous at its end; the energy balance is checked at each row (EnergyGuard).
// It also marks t_first (the boulder first touches anything) and t' (first upward velocity from
// t_first on). What it hands over, a Recording, is all the derived metrics read.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "common/series.h"
#include "stability.h"
#include "vec.h"

namespace talus {

class World;

// One step's readings of the boulder, at time t of the step's forces (energy.h: positions and
// velocities brought back to t).
struct BoulderReading {
  double t = 0;       // [s]
  double f_boul = 0;  // vertical force of the medium on the boulder [N]
  double v_boul = 0;  // vertical velocity [m/s]
  double z_boul = 0;  // penetration below the first-contact height [m]
  double f_bott = 0;  // vertical force on the bottom wall [N]
  double vx = 0;      // horizontal (x) velocity, for the tangential restitution [m/s]
  double ek = 0;      // kinetic energy, translation and spin [J]
};

// Everything an impact run recorded.
struct Recording {
  std::vector<BoulderReading> steps;    // one per step
  std::vector<common::SeriesRow> rows;  // one per series interval
  std::uint64_t steps_per_row = 1;      // steps in every row but the last, which holds the rest
  double dt = 0;
  double t_first = -1;                  // first contact of the boulder; -1: never
  double t_prime = -1;                  // t': first V_boul > 0 from t_first on; -1: never
  double v_end = 0;                     // vertical velocity after the last step (half step)
  double energy_drift = 0;              // max |E_t - E_t0| / E_kb0 at the rows
};

// What the recorder is told about the run.
struct RecorderSetup {
  std::size_t boulder = 0;      // the boulder's body index
  std::size_t bottom = 0;       // the bottom wall's index
  double dt = 0;                // the world's time step [s]
  double z0 = 0;                // the boulder's first-contact height [m]
  double ekb0 = 0;              // its initial kinetic energy: the energy guard's scale [J]
  double series_interval = 0;   // [s]
  double energy_tolerance = 0;  // the guard's tolerance, relative to ekb0
  double time_step_factor = 0;  // named in the guard's message
  std::uint64_t max_steps = 0;  // the most steps the run may take
};

class SeriesRecorder {
 public:
  explicit SeriesRecorder(const RecorderSetup& setup);

  // Reads the world after a step; writes a row when the interval is complete or `last_step`.
  // Throws Unstable when a row's energy drift exceeds the tolerance.
  const BoulderReading& record(const World& world, bool last_step);
  double t_prime() const { return rec_.t_prime; }
  // Closes an interval left open (a run stopped early) and hands the recording over.
  Recording finish(const World& world);

 private:
  BoulderReading read(const World& world) const;
  void write_row(const World& world, bool check_energy);

  RecorderSetup setup_;
  Recording rec_;
  std::optional<EnergyGuard> guard_;  // made after the first step
  double f_bott0_ = 0;                // F_bott at the first step: dF_bott's origin
  double sum_f_boul_ = 0, sum_f_bott_ = 0;
  std::uint64_t in_row_ = 0;          // steps in the open interval
};

}  // namespace talus
