// The DEM world: bodies, walls, materials, contacts, and the step loop (MODEL.md 1-3).
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "body.h"
#include "broad_phase.h"
#include "material.h"
#include "stability.h"
#include "validity.h"
#include "time_step.h"
#include "wall.h"

namespace talus {

// Worlds with fewer bodies run the step loop on one thread whatever was asked: below this size
// OpenMP's fork-join at every pass of every step costs more than the parallel work saves
// (README "Threads"; results are the same either way).
inline constexpr std::size_t kParallelFromBodies = 4000;

struct Settings {
  int dimension = 3;                // 2: centres in y = 0, moving in x-z, spinning about y
  Vec3 gravity{0, 0, -9.81};
  double time_step_factor = 0.2;    // f in dt = f t_crit, when no step is fixed
  double skin = 0;                  // Verlet skin [m]; 0: kSkinPerRadius x the largest grain radius
  double skin_lifetime_steps = kSkinLifetimeSteps;  // a fast body's margin: its |v| x this many
                                    // steps (broad_phase.h); 0: every margin half the skin
  double newton_damping = 0;        // lambda; deposition and quasi-static runs only (MODEL.md 3)
  double max_speed = 1e3;           // guard: a body faster than this [m/s] is a blow-up
  double max_overlap = 1.0;         // guard: overlap / smaller radius beyond this ends the run:
                                    // Unstable when dt > t_crit, else OutsideValidity
  int threads = 0;                  // 0: every core; small worlds (< kParallelFromBodies) run on one
};

class World {
 public:
  explicit World(Settings settings = {});

  const Settings& settings() const { return settings_; }
  void set_newton_damping(double lambda) { settings_.newton_damping = lambda; }
  void set_gravity(const Vec3& g) { settings_.gravity = g; }
  void set_threads(int threads);
  int threads() const { return threads_; }

  // Materials: bodies and walls refer to them by index. Changing one updates every live
  // contact's constants and keeps its history (the switch to the impact set, MODEL.md 5.2).
  std::uint16_t add_material(const Material& m);
  void set_material(std::uint16_t id, const Material& m);
  const std::vector<Material>& materials() const { return materials_; }

  // Grains come first, boulders after them (a boulder is any sphere kept out of the grid).
  std::size_t add_grain(const Vec3& x, double r, std::uint16_t material = 0);
  std::size_t add_boulder(const Vec3& x, double r, std::uint16_t material = 0);
  std::size_t add_wall(const Wall& wall);
  // Bottom z = 0 and the sides of the L x W box (2D: bottom, x = 0 and x = L).
  void add_box(double length, double width, std::uint16_t material = 0, bool moments = false);
  void remove_grains(const std::vector<char>& remove);
  // Every grain's radius times `factor`, with its mass and inertia (radius growth: the compaction
  // of a triaxial sample, MODEL.md 5.8). Live contacts keep their history and take the new
  // radii's constants; an automatic step is taken again once the radii changed by 1 %.
  void scale_grain_radii(double factor);

  // A wall's translation velocity from the next step on (walls start at rest).
  void set_wall_velocity(std::size_t wall, const Vec3& velocity);
  // What the bodies did to each wall in the last step: the force on the wall (the sum of its
  // contacts' forces, opposite to what they put on the bodies), the sum of its touching contacts'
  // normal stiffnesses, and their number.
  struct WallLoad {
    Vec3 force = Vec3::Zero();
    double stiffness = 0;
    std::size_t contacts = 0;
  };
  std::vector<WallLoad> wall_loads() const;

  Bodies& bodies() { return bodies_; }
  const Bodies& bodies() const { return bodies_; }
  std::size_t grain_count() const { return n_grains_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const ContactSet& contacts() const { return contacts_; }

  // Time step: fixed by set_time_step, else f x the critical step, recomputed when bodies,
  // walls or materials change.
  void set_time_step(double dt);
  double time_step();
  double dt() const { return dt_; }  // the step in use (0 before the first step when automatic)
  CriticalStep critical_step() const;

  // One leapfrog step: contact lists if stale, contact forces, then velocities and positions.
  // Throws Unstable on NaN/Inf, runaway speed or excessive overlap at a step beyond the critical
  // step; OutsideValidity on excessive overlap at a step within it (validity.h).
  void step();
  void run(std::uint64_t steps);

  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  std::size_t rebuilds() const { return broad_.rebuilds(); }
  // Memory held by bodies, contacts, step records and the neighbour search [bytes].
  std::size_t bytes() const;

 private:
  void prepare();
  void compute_contacts();
  void integrate();
  void move_walls();
  [[noreturn]] void raise_guard() const;
  struct Exchange {
    Vec3 f, ta, tb;
    double ws, wb, wt;
  };
  static Exchange exchange(const Contact& c, double ra, double rb);
  void structure_changed();

  Settings settings_;
  int threads_ = 1;         // asked for
  int active_threads_ = 1;  // used: 1 for small worlds, where fork-join costs more than it saves
  std::vector<Material> materials_;
  Bodies bodies_;
  std::size_t n_grains_ = 0;
  std::vector<Wall> walls_;
  ContactSet contacts_;
  // Per-step results of the contacts, written by the contact pass, read by the body pass: the
  // bodies then gather compact records instead of whole contacts (live: the contact's state).
  std::vector<Exchange> pair_out_, wall_out_;
  std::vector<std::uint8_t> pair_live_, wall_live_;
  BroadPhase broad_;
  bool lists_stale_ = true;
  // Since the lists were built, the largest displacement beyond a body's margin, and beyond twice
  // it [m] (negative: within; lists_stale_ forces the first build).
  double excess_ = -std::numeric_limits<double>::infinity(), wall_excess_ = excess_;
  double grown_ = 0;   // largest radius growth since the lists were built [m]
  double moved_ = 0;   // largest wall translation since the lists were built [m]
  double scaled_since_step_ = 1;  // radius growth since the automatic step was taken
  double skin_ = 0;
  double skin_cap_ = 0;  // the largest margin [m]
  double dt_ = 0;
  bool dt_fixed_ = false;
  double time_ = 0;
  std::uint64_t steps_ = 0;
  // Guard readings of the last step.
  std::size_t bad_bodies_ = 0;
  double worst_overlap_ = 0;
};

}  // namespace talus
