// The triaxial test (MODEL.md 5.8): moving walls and their loads, radius growth, compaction to the
// confining pressure, the lateral servo, and the strength of frictionless against frictional grains.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/mohr_coulomb.h"
#include "common/triaxial.h"
#include "common/json_schema.h"
#include "common/scene_rules.h"
#include "common/schemas.h"
#include "result_json.h"
#include "scene.h"
#include "scenes/triaxial.h"
#include "world.h"

namespace talus {
namespace {

namespace tx = common::triaxial;

// A grain pressed into a wall by a fixed overlap: the wall's load is k_n u_n along -n with
// k_n = E_n r (MODEL.md 2, sphere-wall), one contact, its stiffness k_n.
TEST(MovingWalls, LoadOfAGrainPressedIntoAWallIsItsSpringForce) {
  Settings s;
  s.gravity = Vec3::Zero();
  World world(s);
  Material m;
  m.friction_deg = 0;
  world.add_material(m);
  const double r = 0.2, u = 1e-4;
  world.add_grain(Vec3(0, 0, r - u), r);
  world.bodies().motion[0] = Motion::fixed;
  world.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "floor"});
  world.set_time_step(1e-5);  // nothing moves: no critical step to take it from
  world.step();
  const std::vector<World::WallLoad> loads = world.wall_loads();
  ASSERT_EQ(loads.size(), 1u);
  EXPECT_EQ(loads[0].contacts, 1u);
  EXPECT_NEAR(loads[0].stiffness, m.normal_modulus * r, 1e-6 * m.normal_modulus * r);
  EXPECT_NEAR(loads[0].force.z(), -m.normal_modulus * r * u, 1e-6 * m.normal_modulus * r * u);
  EXPECT_NEAR(loads[0].force.x(), 0, 1e-9);
}

// A wall moving at v reaches a fixed grain at the time the gap says, and its plane moves by v dt
// per step whatever the step's contacts.
TEST(MovingWalls, AWallTranslatesAtItsVelocityAndMeetsAGrainOnTime) {
  Settings s;
  s.gravity = Vec3::Zero();
  World world(s);
  world.add_material(Material{});
  const double r = 0.2, gap = 0.01013, v = 0.5;  // gap / (v dt) = 202.6: no tie
  world.add_grain(Vec3(0, 0, r + gap), r);
  world.bodies().motion[0] = Motion::fixed;
  const std::size_t w = world.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "press"});
  world.set_wall_velocity(w, Vec3(0, 0, v));
  const double dt = 1e-4;
  world.set_time_step(dt);
  std::uint64_t steps = 0;
  while (world.wall_loads()[w].contacts == 0 && steps < 100000) {
    world.step();
    ++steps;
  }
  // Contact is seen by the step whose start has the wall past the gap: after ceil(gap / (v dt)) moves.
  EXPECT_EQ(steps, std::uint64_t(std::ceil(gap / (v * dt))) + 1);
  EXPECT_NEAR(world.walls()[w].point.z(), double(steps) * v * dt, 1e-12);
}

// Growth scales mass as r^3 and inertia as r^5; contacts then feel the new radii.
TEST(RadiusGrowth, MassInertiaAndOverlapFollowTheRadius) {
  Settings s;
  s.gravity = Vec3::Zero();
  World world(s);
  Material m;
  world.add_material(m);
  const double r = 0.2;
  world.add_grain(Vec3(0, 0, 0), r);
  world.add_grain(Vec3(2 * r, 0, 0), r);  // just touching
  // Held in place (kinematic at rest: two fixed bodies have no contact, broad_phase.cpp).
  for (std::size_t i = 0; i < 2; ++i) world.bodies().motion[i] = Motion::kinematic;
  const double m0 = world.bodies().m[0], i0 = world.bodies().inertia(0);
  world.set_time_step(1e-5);
  world.step();
  world.scale_grain_radii(1.001);
  EXPECT_NEAR(world.bodies().m[0], m0 * std::pow(1.001, 3), 1e-12 * m0);
  EXPECT_NEAR(world.bodies().inertia(0), i0 * std::pow(1.001, 5), 1e-12 * i0);
  world.step();
  const Contact& c = world.contacts().pairs.at(0);
  ASSERT_TRUE(c.touching());
  EXPECT_NEAR(c.un, 2 * r * 0.001, 1e-12);
  // k_n of two equal spheres: E_n r (2 E r r / (r + r)) at the grown radius.
  EXPECT_NEAR(c.k.kn, m.normal_modulus * r * 1.001, 1e-6 * m.normal_modulus);
}

TriaxialSpec small(double friction_deg, bool rolling, double sigma_3 = 1e5) {
  TriaxialSpec t;
  t.grains = 400;
  t.confining_pressure = sigma_3;
  t.max_axial_strain = 0.04;
  t.series_strain = 1e-3;
  t.contact.friction_deg = friction_deg;
  if (!rolling) t.contact.rolling_stiffness = t.contact.rolling_limit = 0;
  t.threads = 1;
  return t;
}

// Compaction reaches sigma_3 on every axis within 2 % (the test's own requirement), the servo
// then holds the lateral stress within 2 % all through the shear, and the test is quasi-static
// at the default rate. The frictional sample (phi 45 deg, rolling resistance) is far stronger
// than the same grains without friction or rolling resistance, whose peak angle stays below
// 12 deg: frictionless spheres reach a macroscopic friction coefficient of about 0.1 (phi about
// 6 deg; Peyneau & Roux 2008, Phys. Rev. E 78, 011307), and a dense frictional one well above 30.
TEST(Triaxial, CompactsHoldsSigma3AndFrictionMakesTheStrength) {
  const TriaxialResult frictional = run_triaxial(small(45, true));
  EXPECT_LE(std::abs(frictional.compaction.mean_stress / 1e5 - 1), 0.01);
  EXPECT_LE(frictional.compaction.stress_error, 0.02);
  EXPECT_GT(frictional.compaction.porosity, 0.3);
  EXPECT_LT(frictional.compaction.porosity, 0.5);
  ASSERT_FALSE(frictional.rows.empty());
  EXPECT_LE(frictional.sigma3_max_deviation, tx::kConfinementTolerance);
  EXPECT_LT(frictional.max_inertial_number, tx::kMaxInertialNumber);
  for (const TriaxialRow& row : frictional.rows) {
    if (row.axial_strain >= tx::kConfinementFromStrain) {
      EXPECT_NEAR(row.sigma_3, 1e5, 2e3) << row.axial_strain;
    }
  }
  EXPECT_GE(frictional.rows.back().axial_strain, 0.04);

  const TriaxialResult smooth = run_triaxial(small(0, false));
  const double phi_frictional = triaxial_peak(frictional.rows).friction_deg;
  const double phi_smooth = triaxial_peak(smooth.rows).friction_deg;
  EXPECT_LT(phi_smooth, 12);
  EXPECT_GT(phi_smooth, 0);
  EXPECT_GT(phi_frictional, 30);
  // A frictionless packing does not dilate much: its volumetric strain stays within a few 1e-3.
  for (const TriaxialRow& row : smooth.rows) EXPECT_LT(std::abs(row.volumetric_strain), 0.01);
}

// Too fast a press is not quasi-static: the inertial number passes 1e-3 and the result says so
// in its validity flags (the numbers are still reported).
TEST(Triaxial, AFastPressIsFlaggedNotQuasiStatic) {
  TriaxialSpec t = small(45, true);
  t.strain_rate = 0.5;  // I = 0.5 x 0.4 m x sqrt(2700 / 1e5) = 0.03
  t.max_axial_strain = 0.005;
  const TriaxialResult r = run_triaxial(t);
  EXPECT_GT(r.max_inertial_number, tx::kMaxInertialNumber);
  const nlohmann::json m = app::triaxial_metrics_json(t, r);
  EXPECT_FALSE(m["validity"]["ok"].get<bool>());
  ASSERT_FALSE(m["validity"]["flags"].empty());
  EXPECT_EQ(m["validity"]["flags"][0]["name"], tx::kQuasiStatic);
  EXPECT_TRUE(m["peak_q"].is_number());
  // The shear went past the modulus' fit range (0.005 > kYoungStrain): the modulus is known.
  EXPECT_TRUE(m["young_modulus"].is_number());
}

// The biaxial (2D) test compacts and holds sigma_3 as the 3D one does.
TEST(Triaxial, BiaxialCompactsAndHoldsSigma3) {
  TriaxialSpec t = small(30, true);
  t.medium.dimension = 2;
  t.grains = 300;
  t.max_axial_strain = 0.02;
  const TriaxialResult r = run_triaxial(t);
  EXPECT_LE(std::abs(r.compaction.mean_stress / 1e5 - 1), 0.01);
  EXPECT_LE(r.compaction.stress_error, 0.02);
  EXPECT_LE(r.sigma3_max_deviation, tx::kConfinementTolerance);
  EXPECT_GT(triaxial_peak(r.rows).friction_deg, 10);
}

// Determinism: the same test on one thread and on two gives the same numbers, bit for bit
// (a sample above kParallelFromBodies, so that the two-thread run does run in parallel; biaxial
// at 1 MPa, a loose tolerance and a time step of 0.5 t_crit, where it compacts in the fewest
// steps: 10 354 of its 10 467, about 12 s in a Release build, 9 times that sanitized). Also: a high pressure compacts
// without crushing the sample while its network forms (a loose growth of 8 % a cycle once did).
TEST(Triaxial, SameNumbersWhateverTheThreadCount) {
  TriaxialSpec t = small(45, true, 1e6);
  t.time_step_factor = 0.5;
  t.medium.dimension = 2;
  t.grains = int(kParallelFromBodies) + 100;
  t.compaction_tolerance = 0.05;
  t.max_axial_strain = 0.0005;
  t.series_strain = 1e-4;
  const TriaxialResult one = run_triaxial(t);
  t.threads = 2;
  const TriaxialResult two = run_triaxial(t);
  ASSERT_EQ(two.threads, 2);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.compaction.steps, two.compaction.steps);
  EXPECT_EQ(one.compaction.radius_scale, two.compaction.radius_scale);
  ASSERT_EQ(one.rows.size(), two.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) {
    EXPECT_EQ(one.rows[i].q, two.rows[i].q) << i;
    EXPECT_EQ(one.rows[i].volumetric_strain, two.rows[i].volumetric_strain) << i;
    EXPECT_EQ(one.rows[i].sigma_3, two.rows[i].sigma_3) << i;
    EXPECT_EQ(one.rows[i].coordination, two.rows[i].coordination) << i;
  }
}

// The schema's defaults (filled in from schemas/scene.schema.json) are the engine's.
TEST(TriaxialScene, SchemaDefaultsAreTheEngines) {
  const nlohmann::json filled = common::with_defaults(nlohmann::json{{"kind", "triaxial"}}, common::scene_schema().document());
  ASSERT_TRUE(filled["triaxial"].contains("grains"));
  const app::Scene s = app::parse_scene(filled);
  ASSERT_EQ(s.kind, app::SceneKind::triaxial);
  const TriaxialSpec engine;
  EXPECT_EQ(s.triaxial.grains, engine.grains);
  EXPECT_EQ(s.triaxial.confining_pressure, engine.confining_pressure);
  EXPECT_EQ(s.triaxial.strain_rate, engine.strain_rate);
  EXPECT_EQ(s.triaxial.max_axial_strain, engine.max_axial_strain);
  EXPECT_EQ(s.triaxial.damping, engine.damping);
  EXPECT_EQ(s.triaxial.compaction_tolerance, engine.compaction_tolerance);
  EXPECT_EQ(s.triaxial.series_strain, engine.series_strain);
  EXPECT_EQ(s.triaxial.contact.friction_deg, Material{}.friction_deg);
  const app::Scene given = app::parse_scene(nlohmann::json::parse(
      R"({"kind": "triaxial", "dimension": 2, "triaxial": {"grains": 500, "confining_pressure": 3e5}, "fidelity": {"time_step_factor": 0.3}})"));
  EXPECT_EQ(given.triaxial.grains, 500);
  EXPECT_EQ(given.triaxial.confining_pressure, 3e5);
  EXPECT_EQ(given.triaxial.medium.dimension, 2);
  EXPECT_EQ(given.triaxial.time_step_factor, 0.3);
}

TEST(TriaxialScene, BadTestsAreRefusedWithTheirPointers) {
  auto pointers = [](const nlohmann::json& scene) {
    std::vector<std::string> p;
    for (const common::Violation& v : common::scene_violations(scene)) p.push_back(v.pointer);
    return p;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(pointers(nlohmann::json::parse(R"({"kind": "triaxial", "triaxial": {"grains": 10}})")), V{"/triaxial/grains"});
  EXPECT_EQ(pointers(nlohmann::json::parse(R"({"kind": "triaxial", "triaxial": {"confining_pressure": -1}})")),
            V{"/triaxial/confining_pressure"});
  EXPECT_EQ(pointers(nlohmann::json::parse(R"({"kind": "triaxial", "triaxial": {"max_axial_strain": 0.001, "series_strain": 0.005}})")),
            V{"/triaxial/series_strain"});
  EXPECT_TRUE(pointers(nlohmann::json::parse(R"({"kind": "triaxial"})")).empty());
}

}  // namespace
}  // namespace talus
