// The contact law's plastic limits and their dissipation (issue tests 3, 4, 10 and 11).
#include <gtest/gtest.h>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

// Test 3: a sphere held with overlap u0 on the bottom wall and pushed tangentially at constant
// speed: |F_s| = min(k_s s, mu F_n), and the plastic work is mu F_n x (s - mu F_n / k_s).
TEST(ContactLaw, CoulombSlidingCapAndDissipation) {
  Material mat = Material::impact();
  mat.friction_deg = 30;
  World w = make_world(mat);
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const double r = 0.2, u0 = 1e-3, v = 0.5;
  const std::size_t i = w.add_grain(Vec3(0, 0, r - u0), r);
  w.bodies().motion[i] = Motion::kinematic;
  w.bodies().v[i] = Vec3(v, 0, 0);
  w.set_time_step(1e-5);
  const std::uint64_t steps = 2000;  // slip 1e-2 m
  w.run(steps);
  const Contact& c = w.contacts().walls.at(0);
  const PairConstants k = pair_constants(mat, r, mat, r);
  const double fn = k.kn * u0;
  const double limit = std::tan(30 * std::numbers::pi / 180) * fn;
  const double slip = v * w.time();
  ASSERT_TRUE(c.touching());
  EXPECT_TRUE(c.state & kSliding);
  EXPECT_NEAR(c.fs.norm() / limit, 1.0, 1e-12);
  EXPECT_LT(c.fs.x(), 0);  // opposes the motion
  EXPECT_NEAR(w.bodies().f[i].x() / -limit, 1.0, 1e-12);
  const Energy e = measure_energy(w);
  const double expected = limit * (slip - limit / k.ks);
  EXPECT_NEAR(e.eds / expected, 1.0, 2e-3);  // the yield step is the only discretisation
  // Work done by the imposed motion = stored elastic energy + plastic work.
  const double work_in = limit * slip - 0.5 * limit * limit / k.ks;
  const double shear_stored = e.es - 0.5 * fn * fn / k.kn;
  EXPECT_NEAR(shear_stored / (0.5 * limit * limit / k.ks), 1.0, 1e-9);
  EXPECT_NEAR((e.eds + shear_stored) / work_in, 1.0, 2e-3);
  EXPECT_EQ(e.edb, 0.0);
  EXPECT_EQ(e.edt, 0.0);
}

namespace {
// Sphere B spun about `axis` against a fixed sphere A, at overlap u0 (normal along z).
struct Spin {
  World w;
  std::size_t a, b;
  PairConstants k;
  double fn;
  explicit Spin(const Material& m = Material::impact()) : w(make_world(m)) {
    const double r = 0.2, u0 = 1e-3;
    a = w.add_grain(Vec3::Zero(), r);
    b = w.add_grain(Vec3(0, 0, 2 * r - u0), r);
    w.bodies().motion[a] = Motion::fixed;
    w.bodies().motion[b] = Motion::kinematic;
    w.set_time_step(1e-5);
    k = pair_constants(m, r, m, r);
    fn = k.kn * u0;
  }
  // Turns B by `angle` about `axis` in n steps.
  void turn(const Vec3& axis, double angle, int n = 1000) {
    w.bodies().w[b] = axis * (angle / (n * w.time_step()));
    w.run(n);
  }
  const Contact& contact() const { return w.contacts().pairs.at(0); }
};
}  // namespace

TEST(ContactLaw, BendingElasticBelowLimitPlasticBeyond) {
  Spin s;
  const double limit = s.k.eta * s.fn;
  const double theta_el = limit / s.k.kb;
  // Below the limit: forth and back, the moment returns to zero and nothing is dissipated.
  s.turn(Vec3::UnitX(), 0.5 * theta_el);
  EXPECT_NEAR(s.contact().mb.norm() / (0.5 * limit), 1.0, 1e-9);
  s.turn(Vec3::UnitX(), -0.5 * theta_el);
  EXPECT_LT(s.contact().mb.norm(), 1e-9 * limit);
  EXPECT_EQ(measure_energy(s.w).edb, 0.0);
  // Beyond: the moment stays at eta_b F_n and the dissipation is the limit x plastic rotation.
  const double theta = 3 * theta_el;
  s.turn(Vec3::UnitX(), theta);
  EXPECT_NEAR(s.contact().mb.norm() / limit, 1.0, 1e-12);
  EXPECT_TRUE(s.contact().state & kBending);
  EXPECT_NEAR(measure_energy(s.w).edb / (limit * (theta - theta_el)), 1.0, 1e-3);
  EXPECT_EQ(measure_energy(s.w).edt, 0.0);
}

// Without its twisting sub-model (the peers' trajectory check: LIGGGHTS has none) a twist
// about the normal leaves no moment and no dissipation, and bending is untouched.
TEST(ContactLaw, TwistingOffLeavesNoMomentAboutTheNormal) {
  Material m = Material::impact();
  m.twisting = false;
  Spin s(m);
  const PairConstants on = pair_constants(Material::impact(), 0.2, Material::impact(), 0.2);
  EXPECT_EQ(s.k.kt, 0.0);
  EXPECT_EQ(s.k.kb, on.kb);
  s.turn(Vec3::UnitZ(), 1.0);
  EXPECT_EQ(s.contact().mt, 0.0);
  EXPECT_EQ(s.w.bodies().t[s.b].z(), 0.0);
  EXPECT_EQ(measure_energy(s.w).edt, 0.0);
  s.turn(Vec3::UnitX(), 1e-3);  // bending still resists
  EXPECT_GT(s.contact().mb.norm(), 0.0);
}

TEST(ContactLaw, TwistingElasticBelowLimitPlasticBeyond) {
  Spin s;
  const double limit = s.k.eta * s.fn;
  const double theta_el = limit / s.k.kt;
  s.turn(Vec3::UnitZ(), 0.8 * theta_el);
  EXPECT_NEAR(std::abs(s.contact().mt) / (0.8 * limit), 1.0, 1e-9);
  EXPECT_LT(s.contact().fs.norm(), 1e-12);  // a twist slips nothing
  s.turn(Vec3::UnitZ(), -0.8 * theta_el);
  EXPECT_LT(std::abs(s.contact().mt), 1e-9 * limit);
  EXPECT_EQ(measure_energy(s.w).edt, 0.0);
  const double theta = 4 * theta_el;
  s.turn(Vec3::UnitZ(), -theta);
  EXPECT_NEAR(s.contact().mt / limit, 1.0, 1e-12);  // opposes the (negative) twist
  EXPECT_TRUE(s.contact().state & kTwisting);
  EXPECT_NEAR(measure_energy(s.w).edt / (limit * (theta - theta_el)), 1.0, 1e-3);
  EXPECT_EQ(measure_energy(s.w).edb, 0.0);
  // The moment acts on the bodies: B feels +M_tw, A the opposite.
  EXPECT_NEAR(s.w.bodies().t[s.b].z(), limit, 1e-9 * limit);
  EXPECT_NEAR(s.w.bodies().t[s.a].z(), -limit, 1e-9 * limit);
}

namespace {
// A sphere resting on the bottom wall at its equilibrium overlap.
std::size_t resting_sphere(World& w, double r) {
  const double g = -w.settings().gravity.z();
  const PairConstants k = pair_constants(w.materials()[0], r, w.materials()[0], r);
  const double u = sphere_mass(r) * g / k.kn;
  return w.add_grain(Vec3(0, 0, r - u), r);
}
}  // namespace

// Test 10: launched sliding without spin, friction makes it roll at 5/7 of its speed.
TEST(ContactLaw, SlidingBecomesRollingAtFiveSevenths) {
  Material mat = Material::impact();
  mat.friction_deg = 20;
  mat.rolling_stiffness = 0;
  mat.rolling_limit = 0;
  World w = make_world(mat, 3, Vec3(0, 0, -9.81));
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const double r = 0.2, v0 = 2.0;
  const std::size_t i = resting_sphere(w, r);
  w.bodies().v[i] = Vec3(v0, 0, 0);
  const double mu = std::tan(20 * std::numbers::pi / 180);
  const double t_roll = 2 * v0 / (7 * mu * 9.81);  // end of sliding
  while (w.time() < 0.5 * t_roll) w.step();
  EXPECT_GT(w.bodies().v[i].x() - r * w.bodies().w[i].y(), 0.1 * v0);  // still sliding
  while (w.time() < 2 * t_roll) w.step();
  double v = 0, spin = 0;
  const int n = 2000;
  for (int s = 0; s < n; ++s) {  // average over the stick oscillation of the shear spring
    w.step();
    v += w.bodies().v[i].x() / n;
    spin += w.bodies().w[i].y() / n;
  }
  EXPECT_NEAR(v / (5.0 / 7.0 * v0), 1.0, 1e-3);
  EXPECT_NEAR(spin * r / v, 1.0, 1e-3);  // rolling without slip
}

// Test 11: rolling with the wall's moment at its plastic limit eta r m g decelerates at
// 5 eta g / 7 and stops after 7 v0 / (5 eta g).
TEST(ContactLaw, RollingResistanceDecelerationAndStop) {
  Material mat = Material::impact();
  const double g = 9.81, r = 0.2, v0 = 1.0, eta = mat.rolling_limit;
  World w = make_world(mat, 3, Vec3(0, 0, -g));
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, true, "bottom"});
  const std::size_t i = resting_sphere(w, r);
  w.bodies().v[i] = Vec3(v0, 0, 0);
  w.bodies().w[i] = Vec3(0, v0 / r, 0);
  const double decel = 5 * eta * g / 7, t_stop = v0 / decel;
  while (w.time() < 0.5 * t_stop) w.step();
  EXPECT_NEAR((v0 - w.bodies().v[i].x()) / (decel * w.time()), 1.0, 0.02);
  while (w.bodies().v[i].x() > 0 && w.time() < 2 * t_stop) w.step();
  EXPECT_NEAR(w.time() / t_stop, 1.0, 0.02);
  EXPECT_GT(measure_energy(w).edb, 0.9 * 0.5 * sphere_mass(r) * v0 * v0 * 7 / 5);
}
