// Critical step, the loud failure of a too-large step (issue test 6), and the energy guard.
#include <gtest/gtest.h>

#include <cstring>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

// Grains of radii 0.1 and 0.3 m above a wall: the worst pair is the small grain against the
// large one, k_n = 2 E r1 r2 / (r1 + r2) = 1.5 E 0.1 > the wall's E 0.1.
TEST(TimeStep, MatchesHandCalculation) {
  World w = make_world(Material::impact());
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  w.add_grain(Vec3(0, 0, 1), 0.3);
  const std::size_t small = w.add_grain(Vec3(2, 0, 1), 0.1);
  const double E = 2e8, m = 2700 * 4.0 / 3.0 * std::numbers::pi * 1e-3;
  const CriticalStep c = w.critical_step();
  EXPECT_EQ(c.body, small);
  EXPECT_FALSE(c.rotational);
  EXPECT_NEAR(c.stiffness, 2 * E * 0.1 * 0.3 / 0.4, 1e-6);
  EXPECT_NEAR(c.dt, std::sqrt(m / (1.5 * E * 0.1)), 1e-12);
  EXPECT_NEAR(w.time_step(), 0.2 * c.dt, 1e-15);

  // With a stiff rolling spring the rotation sets it: sqrt(I / k_b), k_b = beta k_s r1 r2.
  Material stiff = Material::impact();
  stiff.rolling_stiffness = 10;
  w.set_material(0, stiff);
  const CriticalStep r = w.critical_step();
  const double kb = 10 * 0.3 * 1.5 * E * 0.1 * 0.1 * 0.3;
  EXPECT_TRUE(r.rotational);
  EXPECT_EQ(r.body, small);
  EXPECT_NEAR(r.dt, std::sqrt(0.4 * m * 0.01 / kb), 1e-12);

  // A boulder brings a stiffer partner: 2 E r R / (r + R) for the small grain.
  w.set_material(0, Material::impact());
  w.add_boulder(Vec3(5, 0, 3), 2.2);
  EXPECT_NEAR(w.critical_step().stiffness, 2 * E * 0.1 * 2.2 / 2.3, 1e-6);
}

TEST(Stability, ThreeTimesTheCriticalStepFailsLoudly) {
  Settings s;
  s.threads = 1;
  World w(s);
  w.add_material(Material::impact());
  add_lattice(w, 400, 2.5);
  const double dt = 3 * w.critical_step().dt;
  w.set_time_step(dt);
  std::uint64_t steps = 0;
  std::string what;
  try {
    while (steps < 2000) {
      w.step();
      ++steps;
    }
  } catch (const Unstable& e) {
    what = e.what();
  }
  EXPECT_LT(steps, 500u) << "no blow-up detected";
  EXPECT_NE(what.find("unstable"), std::string::npos) << what;
  std::printf("3 x t_crit: '%s' after %llu steps\n", what.c_str(), (unsigned long long)steps);
  // The same bed at the default step runs on.
  World ok(s);
  ok.add_material(Material::impact());
  add_lattice(ok, 400, 2.5);
  EXPECT_NO_THROW(ok.run(2000));
}

TEST(Stability, EnergyGuardNamesTheDrift) {
  World w = make_world(Material::impact(), 3, Vec3(0, 0, -9.81));
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const std::size_t i = w.add_grain(Vec3(0, 0, 1), 0.2);
  w.step();
  EnergyGuard guard(w, 10.0, 0.01);
  EXPECT_NO_THROW(guard.check(w));
  w.bodies().v[i].z() -= 1.0;  // energy from nowhere
  try {
    guard.check(w);
    FAIL() << "drift not detected";
  } catch (const Unstable& e) {
    EXPECT_NE(std::string(e.what()).find("energy balance drift"), std::string::npos);
  }
}

// The guard names its scale and context, and the time the energies refer to (one step back).
TEST(Stability, EnergyGuardMessageNamesScaleAndContext) {
  World w = make_world(Material::impact(), 3, Vec3(0, 0, -9.81));
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const std::size_t i = w.add_grain(Vec3(0, 0, 100), 0.2);  // falling freely
  w.set_time_step(0.25);
  w.step();
  w.step();  // t = 0.5 s; energies of t = 0.25 s
  EnergyGuard guard(w, 10.0, 0.01, "the boulder's initial kinetic energy", "time_step_factor 0.2");
  w.bodies().v[i].z() -= 1.0;
  try {
    guard.check(w);
    FAIL() << "drift not detected";
  } catch (const Unstable& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("unstable at t = 0.25 s: energy balance drift ", 0), 0u) << what;
    EXPECT_NE(what.find(" % of the boulder's initial kinetic energy exceeds the tolerance 1 % "
                        "(time_step_factor 0.2)"),
              std::string::npos)
        << what;
  }
}

// The overlap guard at a sound step is the model's validity limit, not instability. A boulder of
// R = 2 m (90 t) at 20 m/s lands on one grain of r = 0.1 m resting on the floor, both on the
// axis (nothing pushes the grain aside). Flattening the grain to one radius on both contacts
// stores at most 1/2 (k_wall + k_boulder) r^2 = 1/2 (E r + 2 E r R / (r + R)) r^2 = 2.9e5 J of
// elastic energy (less with the plastic limit), against the boulder's 1.8e7 J: the overlap must
// pass the smaller radius whatever the step. So it ends outside_validity at f = 0.2 and at half
// that, within the critical step, and never as Unstable.
TEST(Validity, OverlapBeyondTheRadiusAtASoundStepIsOutsideValidity) {
  const double r = 0.1, R = 2.0, v = 20, E = 2e8;
  const double stored = 0.5 * (E * r + 2 * E * r * R / (r + R)) * r * r;
  const double kinetic = 0.5 * sphere_mass(R) * v * v;
  ASSERT_LT(10 * stored, kinetic);  // the premise, from the numbers alone
  for (double f : {0.2, 0.1}) {
    World w = make_world(Material::impact(), 3, Vec3(0, 0, -9.81));
    w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
    w.add_grain(Vec3(0, 0, r), r);
    const std::size_t b = w.add_boulder(Vec3(0, 0, 2 * r + R + 1e-3), R);
    w.bodies().v[b] = Vec3(0, 0, -v);
    w.set_time_step(f * w.critical_step().dt);
    std::string what, limit;
    bool unstable = false;
    try {
      w.run(20000);
    } catch (const OutsideValidity& e) {
      what = e.what();
      limit = e.limit();
    } catch (const Unstable& e) {
      unstable = true;
      what = e.what();
    }
    EXPECT_FALSE(unstable) << "f = " << f << ": " << what;
    EXPECT_EQ(limit, "overlap") << what;
    // The message names the limit (in the shared form), by how much and when.
    EXPECT_EQ(common::exceeded_limit(what), std::optional<std::string>("overlap")) << what;
    EXPECT_EQ(what.rfind("outside validity (overlap): at t = ", 0), 0u) << what;
    EXPECT_NE(what.find("of the smaller radius, "), std::string::npos) << what;
    EXPECT_NE(what.find(" % beyond the limit 1"), std::string::npos) << what;
    // The boulder was still coming down: it had not spent its kinetic energy.
    EXPECT_LT(w.bodies().v[b].z(), 0.0) << what;
    std::printf("f = %g: '%s'\n", f, what.c_str());
  }
}
