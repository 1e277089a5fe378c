// The analytic stability boundaries of the leapfrog integrator (MODEL.md 3), found empirically,
// and what stops a run clearly past them (issue "Speed against accuracy: where each method
// fails").
//
// Leapfrog on one linear spring of angular frequency w, x(t+dt) = 2 x(t) - x(t-dt) - (w dt)^2 x(t),
// has the characteristic roots lambda^2 - (2 - (w dt)^2) lambda + 1 = 0: |lambda| = 1 (bounded
// oscillation) while w dt < 2, one real root below -1 (growth by |lambda| per step, alternating
// sign) beyond. So each configuration below is stable iff dt < 2 / w, with w from mechanics alone:
//   grain on a fixed wall, normal spring       w^2 = k_n / m          dt < 2 sqrt(m / k_n)
//   two equal free grains, normal spring       w^2 = k_n / (m / 2)    dt < sqrt(2) sqrt(m / k_n)
//   grain rolling on a fixed wall, bending     w^2 = k_b / I          dt < 2 sqrt(I / k_b)
// The stiffnesses are MODEL.md 2's (wall: k_n = E_n r; equal spheres: k_n = E_n r; wall with
// moments: k_b = beta k_s r r, k_s = alpha k_n) and I = 2/5 m r^2 -- never the engine's t_crit.
//
// "Stable" is decided on the amplitude of the one excited mode: a trial starts from the exact
// equilibrium plus a small deviation a0 and runs kTrialSteps steps (about 640 periods at the
// boundary, where a period is pi steps); it is unstable as soon as the deviation exceeds
// kGrowth x a0. Below the boundary leapfrog's amplitude stays within 1 / sqrt(1 - (w dt / 2)^2)
// of a0 (7 at 0.99 of the limit), above it grows by |lambda| per step (1.094 at 1.001 of the
// limit: x100 within 51 steps), so the verdict flips within about 1e-4 of the analytic factor.
// The deviation stays below 1e-1 of the preload, so the contact lives through every trial and
// the spring stays linear (and the bending moment below its plastic limit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kRadius = 0.1;               // [m]
constexpr double kE = 2e8;                    // E_n [Pa], Material's default
constexpr double kG = 9.81;                   // [m/s2]
constexpr std::uint64_t kTrialSteps = 2000;   // per trial of the sweep
constexpr double kGrowth = 100;               // deviation / a0 beyond which a trial is unstable

// One configuration: a world at equilibrium plus a small deviation of one mode.
struct Oscillator {
  World world;
  double limit = 0;                                 // analytic stability limit of dt [s]
  std::function<double(const World&)> deviation = {};  // |mode deviation| / a0
  double energy_scale = 0;                          // for the energy guard [J]
};

using Make = std::function<Oscillator()>;

// A grain resting on a fixed wall under gravity (preload F_n = m g, overlap delta = m g / k_n),
// lifted by a0 = 1e-3 delta: it bounces on the normal spring about its equilibrium. Frictionless,
// no rolling resistance: the normal spring is the only restoring action.
Oscillator grain_on_wall() {
  Oscillator o{make_world(frictionless(), 3, Vec3(0, 0, -kG))};
  o.world.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const double m = sphere_mass(kRadius), kn = kE * kRadius;
  const double delta = m * kG / kn, z_eq = kRadius - delta, a0 = 1e-3 * delta;
  o.world.add_grain(Vec3(0, 0, z_eq + a0), kRadius);
  o.limit = 2 * std::sqrt(m / kn);
  o.deviation = [=](const World& w) { return std::abs(w.bodies().x[0].z() - z_eq) / a0; };
  o.energy_scale = m * kG * kRadius;
  return o;
}

// Two equal grains A, B pressed together along x. A free pair flies apart, so the contact is kept
// by a preload from two parallel walls, x0 behind A and x1 behind B, of a material 1e4 times
// softer: wall contact k_w = 2 E E_w r / (E + E_w) ~ 2e-4 k_n, overlap 0.1 r each, hence a pair
// overlap k_w 0.1 r / k_n = 2e-5 r. The breathing mode (A and B opposite, +-a0/2, a0 = 1e-3 of the
// pair overlap) has m s'' = -(2 k_n + k_w) s: the pair's w^2 = k_n / (m/2) plus the walls' k_w / m,
// which moves the limit by a factor 1 / sqrt(1 + k_w / (2 k_n)) = 1 - 5e-5, negligible here.
Oscillator pair_between_soft_walls() {
  Oscillator o{make_world(frictionless())};
  Material soft = frictionless();
  soft.normal_modulus = 1e-4 * kE;
  const std::uint16_t wall_material = o.world.add_material(soft);
  const double r = kRadius, m = sphere_mass(r), kn = kE * r;  // 2 E r r / (r + r)
  const double kw = 2 * kE * soft.normal_modulus * r / (kE + soft.normal_modulus);
  const double wall_overlap = 0.1 * r, overlap = kw * wall_overlap / kn;
  const double xb = r - 0.5 * overlap, gap_eq = 2 * xb, a0 = 1e-3 * overlap;
  o.world.add_wall(Wall{Vec3(-xb - r + wall_overlap, 0, 0), Vec3::UnitX(), wall_material, false, "x0"});
  o.world.add_wall(Wall{Vec3(xb + r - wall_overlap, 0, 0), -Vec3::UnitX(), wall_material, false, "x1"});
  o.world.add_grain(Vec3(-xb - 0.5 * a0, 0, 0), r);
  o.world.add_grain(Vec3(xb + 0.5 * a0, 0, 0), r);
  o.limit = std::sqrt(2.0) * std::sqrt(m / kn);
  o.deviation = [=](const World& w) {
    return std::abs(w.bodies().x[1].x() - w.bodies().x[0].x() - gap_eq) / a0;
  };
  o.energy_scale = kw * wall_overlap * r;  // the preload's work over a radius
  return o;
}

// A grain resting on a fixed wall that carries moments (MODEL.md 2's per-wall option), spun about
// y (a tangential axis: pure bending, no twist) at w0. Friction is zero, so the shear force is
// zero whatever the contact point slips and the bending spring is the only restoring moment: the
// spin obeys I w' = -k_b theta, k_b = beta alpha k_n r^2 (r_B := r_A at a wall). beta = 10 makes
// the bending limit 2 sqrt(I / k_b) = 2 sqrt(0.4 / (beta alpha)) sqrt(m / k_n) = 0.37 of the
// normal one, so the normal spring (at rest at its equilibrium) stays stable throughout the sweep
// and past it; with the calibrated beta = 0.01 the normal spring would go unstable first. The
// elastic limit eta = 0.5 is the calibrated one: eta r m g = 5.5 N m, far above the moments of
// the sweep (k_b theta < 0.02 N m with w0 = 1e-6 rad/s and a x100 growth).
Oscillator grain_rolling_on_wall() {
  Material mat = frictionless();
  mat.rolling_stiffness = 10;
  mat.rolling_limit = 0.5;
  Oscillator o{make_world(mat, 3, Vec3(0, 0, -kG))};
  o.world.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, true, "bottom"});
  const double r = kRadius, m = sphere_mass(r), kn = kE * r;
  const double kb = mat.rolling_stiffness * mat.stiffness_ratio * kn * r * r;
  const double inertia = 0.4 * m * r * r, w0 = 1e-6;
  o.world.add_grain(Vec3(0, 0, r - m * kG / kn), r);
  o.world.bodies().w[0] = Vec3(0, w0, 0);
  o.limit = 2 * std::sqrt(inertia / kb);
  o.deviation = [=](const World& w) { return std::abs(w.bodies().w[0].y()) / w0; };
  // The most the bending spring holds elastically: (eta r F_n)^2 / (2 k_b), 2.5e-5 J.
  const double moment_limit = mat.rolling_limit * r * m * kG;
  o.energy_scale = moment_limit * moment_limit / (2 * kb);
  return o;
}

// One trial: stable when the deviation stays within kGrowth over kTrialSteps steps.
bool stable(const Make& make, double factor) {
  Oscillator o = make();
  o.world.set_time_step(factor * o.limit);
  try {
    for (std::uint64_t s = 0; s < kTrialSteps; ++s) {
      o.world.step();
      if (!(o.deviation(o.world) <= kGrowth)) return false;  // NaN counts as unstable
    }
  } catch (const Unstable&) {
    return false;
  }
  return true;
}

// The empirical boundary, as a factor of the analytic limit: bisection over [0.5, 1.5].
double empirical_factor(const Make& make) {
  double lo = 0.5, hi = 1.5;
  EXPECT_TRUE(stable(make, lo));
  EXPECT_FALSE(stable(make, hi));
  for (int it = 0; it < 16; ++it) {  // 1.5e-5 of the bracket
    const double mid = 0.5 * (lo + hi);
    (stable(make, mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Outcome {
  bool unstable = false;     // ended with talus::Unstable
  std::string what;          // its message
  std::uint64_t steps = 0;   // completed before it
  bool silent_nan = false;   // a non-finite position or spin seen with no exception
};

// A run past the boundary, bounded by max_steps; with_energy_guard checks the energy balance
// after every step as an impact run does (5 % of the oscillator's energy scale).
Outcome run_past(const Make& make, double factor, std::uint64_t max_steps, bool with_energy_guard) {
  Oscillator o = make();
  World& w = o.world;
  w.set_time_step(factor * o.limit);
  Outcome out;
  try {
    w.step();
    ++out.steps;
    EnergyGuard guard(w, o.energy_scale, 0.05, "the oscillator's energy scale");
    while (out.steps < max_steps) {
      w.step();
      ++out.steps;
      if (with_energy_guard) guard.check(w);
      for (std::size_t i = 0; i < w.bodies().size(); ++i)
        if (!w.bodies().x[i].allFinite() || !w.bodies().w[i].allFinite()) out.silent_nan = true;
      if (out.silent_nan) break;
    }
  } catch (const Unstable& e) {
    out.unstable = true;
    out.what = e.what();
  }
  return out;
}

void report(const char* name, const Outcome& o) {
  std::printf("%s: %s after %llu steps%s\n", name, o.unstable ? o.what.c_str() : "no exception",
              (unsigned long long)o.steps, o.silent_nan ? " (non-finite state)" : "");
}

bool names(const Outcome& o, const char* what) { return o.what.find(what) != std::string::npos; }

}  // namespace

TEST(StabilityBoundary, GrainOnWallNormalSpring) {
  const double f = empirical_factor(grain_on_wall);
  std::printf("grain on wall: empirical dt / (2 sqrt(m/k_n)) = %.6f\n", f);
  EXPECT_NEAR(f, 1.0, 0.02);
}

TEST(StabilityBoundary, TwoEqualGrainsNormalSpring) {
  const double f = empirical_factor(pair_between_soft_walls);
  std::printf("two equal grains: empirical dt / (sqrt(2) sqrt(m/k_n)) = %.6f\n", f);
  EXPECT_NEAR(f, 1.0, 0.02);
}

TEST(StabilityBoundary, GrainRollingOnWallBendingSpring) {
  const double f = empirical_factor(grain_rolling_on_wall);
  std::printf("grain rolling on wall: empirical dt / (2 sqrt(I/k_b)) = %.6f\n", f);
  EXPECT_NEAR(f, 1.0, 0.02);
}

// 1.1 x the limit: the step loop's own guards stop the run (no energy guard). On the wall the
// grain is soon thrown off its spring and bounces ever higher (finite, growing energy) until a
// landing overlaps it by more than its radius or it exceeds 1000 m/s; the pair, held by its
// walls, blows up in place.
TEST(StabilityBoundary, PastTheNormalBoundaryTheStepGuardsFire) {
  for (const auto& [name, make] : {std::pair<const char*, Make>{"grain on wall", grain_on_wall},
                                   {"two equal grains", pair_between_soft_walls}}) {
    const Outcome o = run_past(make, 1.1, 200000, false);
    report(name, o);
    EXPECT_FALSE(o.silent_nan) << name;
    ASSERT_TRUE(o.unstable) << name << ": no guard fired in " << o.steps << " steps";
    EXPECT_EQ(o.what.rfind("unstable at t = ", 0), 0u) << o.what;
    EXPECT_TRUE(names(o, "overlap reached") || names(o, "runaway velocity")) << o.what;
  }
}

// 1.1 x the limit under the energy balance check of impact runs (after every step, 5 % of the
// configuration's own energy scale): it fires first on every configuration, within 10 to 200
// steps, as soon as the growing oscillation holds that much energy -- bending included.
TEST(StabilityBoundary, PastTheBoundaryTheEnergyGuardFires) {
  for (const auto& [name, make] :
       {std::pair<const char*, Make>{"grain on wall", grain_on_wall},
        {"two equal grains", pair_between_soft_walls},
        {"grain rolling on wall", grain_rolling_on_wall}}) {
    const Outcome o = run_past(make, 1.1, 20000, true);
    report(name, o);
    EXPECT_FALSE(o.silent_nan) << name;
    ASSERT_TRUE(o.unstable) << name << ": no guard fired in " << o.steps << " steps";
    EXPECT_TRUE(names(o, "energy balance drift")) << o.what;
  }
}

// Bending past its boundary, without the energy check: the spin oscillation grows until the
// moment reaches its plastic limit eta r F_n, which then caps it (the model, not the numerics:
// the state stays bounded and finite, |w| about 4e-2 rad/s). The instability shows only as energy
// created by the integrator and booked as bending work, which the step guards (NaN, speed,
// overlap) do not read: only the energy guard above stops it. Here: no silent NaN, the moment
// sits at its limit, and E_d grows without bound (the signature the energy guard catches).
TEST(StabilityBoundary, PastTheBendingBoundaryThePlasticLimitCapsTheState) {
  Oscillator o = grain_rolling_on_wall();
  World& w = o.world;
  w.set_time_step(1.1 * o.limit);
  const double m = sphere_mass(kRadius), limit = w.materials()[0].rolling_limit * kRadius * m * kG;
  std::string what;
  double edb_half = 0;
  try {
    for (int s = 0; s < 20000; ++s) {
      w.step();
      ASSERT_TRUE(w.bodies().w[0].allFinite() && w.bodies().x[0].allFinite()) << "step " << s;
      if (s == 9999) edb_half = measure_energy(w).edb;
    }
  } catch (const Unstable& e) {
    what = e.what();  // a later guard would be welcome: not asserted either way
  }
  const Energy e = measure_energy(w);
  std::printf("bending at 1.1 x: %s; |w| = %g rad/s, |M_b| / limit = %g, E_d = %g J (%g J at half)\n",
              what.empty() ? "no step guard fired" : what.c_str(), w.bodies().w[0].norm(),
              w.contacts().walls.empty() ? 0.0 : w.contacts().walls[0].mb.norm() / limit, e.edb,
              edb_half);
  if (what.empty()) {
    ASSERT_EQ(w.contacts().walls.size(), 1u);
    EXPECT_NEAR(w.contacts().walls[0].mb.norm() / limit, 1.0, 0.05);
    EXPECT_GT(e.edb, 1.5 * edb_half);  // energy keeps being created and dissipated
    EXPECT_GT(e.edb, 100 * o.energy_scale);
  }
}
