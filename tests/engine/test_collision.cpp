// Binary collisions against the linear law's analytic solution (issue tests 1, 2 and 7).
#include <gtest/gtest.h>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

namespace {

struct Collision {
  double duration;      // from first touch to separation, interpolated to the crossings
  double speed_out;     // separation speed after the collision
};

// A sphere of radius r at speed v0 hits the bottom wall (normal incidence, no gravity).
Collision sphere_on_wall(int dimension, double r, double v0) {
  World w = make_world(frictionless(), dimension);
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  const double gap = 0.01;
  const std::size_t i = w.add_grain(Vec3(0, 0, r + gap), r);
  w.bodies().v[i] = Vec3(0, 0, -v0);
  w.set_time_step(1e-3 * w.critical_step().dt);
  const double t_in = gap / v0;
  while (w.bodies().v[i].z() < 0) w.step();  // approach and compression
  while (w.bodies().x[i].z() <= r) w.step();  // restitution, until separation
  const double vz = w.bodies().v[i].z();
  const double t_out = w.time() - (w.bodies().x[i].z() - r) / vz;
  return {t_out - t_in, vz};
}

}  // namespace

TEST(Collision, SphereWallDurationAndRebound) {
  const double r = 0.2, v0 = 2.0;
  const double kn = Material::impact().normal_modulus * r;  // wall: k_n = E_n r
  const double expected = std::numbers::pi * std::sqrt(sphere_mass(r) / kn);
  const Collision c = sphere_on_wall(3, r, v0);
  EXPECT_NEAR(c.duration / expected, 1.0, 1e-3);
  EXPECT_NEAR(c.speed_out / v0, 1.0, 1e-3);
}

TEST(Collision, SphereSphereDurationAndRebound) {
  World w = make_world(frictionless());
  const double r1 = 0.2, r2 = 0.15, v = 1.5, gap = 0.02;
  const std::size_t a = w.add_grain(Vec3(0, 0, 0), r1);
  const std::size_t b = w.add_grain(Vec3(r1 + r2 + gap, 0, 0), r2);
  w.bodies().v[a] = Vec3(v, 0, 0);
  w.bodies().v[b] = Vec3(-v, 0, 0);
  w.set_time_step(1e-3 * w.critical_step().dt);
  const double m1 = sphere_mass(r1), m2 = sphere_mass(r2), mstar = m1 * m2 / (m1 + m2);
  const double kn = 2 * Material::impact().normal_modulus * r1 * r2 / (r1 + r2);
  const double expected = std::numbers::pi * std::sqrt(mstar / kn);
  auto gap_now = [&] { return (w.bodies().x[b] - w.bodies().x[a]).norm() - r1 - r2; };
  auto closing = [&] { return (w.bodies().v[a] - w.bodies().v[b]).x(); };
  const double t_in = gap / (2 * v);
  while (closing() > 0) w.step();
  while (gap_now() <= 0) w.step();
  const double t_out = w.time() - gap_now() / -closing();
  EXPECT_NEAR((t_out - t_in) / expected, 1.0, 1e-3);
  EXPECT_NEAR(-closing() / (2 * v), 1.0, 1e-3);
  // Momentum is exchanged exactly (equal and opposite forces).
  EXPECT_NEAR(m1 * w.bodies().v[a].x() + m2 * w.bodies().v[b].x(), m1 * v - m2 * v, 1e-9 * m1 * v);
}

// MODEL.md 5.5: a grain of radius R_m dropped on a fixed boulder rebounds after
// t_c = pi sqrt(m / k_n). Under gravity the spring oscillates about the shifted equilibrium
// delta = m g / k_n, so the exact contact time is (pi + 2 asin(delta / A)) / omega with
// A = sqrt(delta^2 + (v / omega)^2); it tends to t_c as g -> 0.
class GrainOnBoulder : public ::testing::TestWithParam<double> {};

TEST_P(GrainOnBoulder, CollisionTime) {
  const double rm = 0.2, rb = GetParam() * rm, g = 9.81, v0 = 3.0;
  World w = make_world(frictionless(), 3, Vec3(0, 0, -g));
  const double gap = 1e-3;
  const std::size_t grain = w.add_grain(Vec3(0, 0, rb + rm + gap), rm);
  const std::size_t boulder = w.add_boulder(Vec3::Zero(), rb);
  w.bodies().motion[boulder] = Motion::fixed;
  w.bodies().v[grain] = Vec3(0, 0, -v0);
  w.set_time_step(1e-3 * w.critical_step().dt);
  const double m = sphere_mass(rm);
  const double kn = 2 * Material::impact().normal_modulus * rm * rb / (rm + rb);
  const double omega = std::sqrt(kn / m);
  auto height = [&] { return w.bodies().x[grain].z() - rb - rm; };
  double t_in = -1, t_out = -1, v_in = 0;
  double h_prev = height(), t_prev = 0;
  while (t_out < 0) {
    const double vz = w.bodies().v[grain].z();
    w.step();
    const double h = height();
    if (t_in < 0 && h <= 0) {  // interpolate the crossing within the step
      t_in = t_prev + (w.time() - t_prev) * h_prev / (h_prev - h);
      v_in = -vz;
    }
    if (t_in >= 0 && h > 0 && w.bodies().v[grain].z() > 0)
      t_out = t_prev + (w.time() - t_prev) * h_prev / (h_prev - h);
    h_prev = h;
    t_prev = w.time();
  }
  const double delta = m * g / kn;
  const double amp = std::hypot(delta, v_in / omega);
  const double exact = (std::numbers::pi + 2 * std::asin(delta / amp)) / omega;
  EXPECT_NEAR((t_out - t_in) / exact, 1.0, 1e-3);
  // And MODEL.md 5.5's t_c, the g -> 0 limit, within the gravity correction.
  EXPECT_NEAR((t_out - t_in) / (std::numbers::pi / omega), 1.0, 3 * delta / amp);
}

INSTANTIATE_TEST_SUITE_P(RbOverRm, GrainOnBoulder, ::testing::Values(1.0, 11.0));

TEST(TwoD, PlaneMotionAndSameCollisionTime) {
  const double r = 0.2, v0 = 2.0;
  const Collision c3 = sphere_on_wall(3, r, v0);
  const Collision c2 = sphere_on_wall(2, r, v0);
  EXPECT_NEAR(c2.duration / c3.duration, 1.0, 1e-9);
  EXPECT_NEAR(c2.speed_out / c3.speed_out, 1.0, 1e-9);

  // Grains thrown with out-of-plane velocity and spin stay in y = 0 and spin about y only.
  World w = make_world(Material::impact(), 2, Vec3(0, 0, -9.81));
  w.add_box(2.0, 0.0);
  EXPECT_EQ(w.walls().size(), 3u);
  const std::size_t a = w.add_grain(Vec3(0.5, 0.3, 0.25), 0.2);
  const std::size_t b = w.add_grain(Vec3(0.85, -0.1, 0.6), 0.2);
  EXPECT_EQ(w.bodies().x[a].y(), 0.0);
  EXPECT_EQ(w.bodies().x[b].y(), 0.0);
  w.bodies().v[a] = Vec3(1, 2, -1);
  w.bodies().w[a] = Vec3(3, 4, 5);
  w.bodies().v[b] = Vec3(-1, -2, -3);
  w.bodies().w[b] = Vec3(-3, -4, 5);
  std::size_t touches = 0;
  for (int s = 0; s < 20000; ++s) {
    w.step();
    for (const Contact& ct : w.contacts().pairs) touches += ct.touching();
  }
  EXPECT_GT(touches, 0u);
  for (std::size_t i : {a, b}) {
    EXPECT_EQ(w.bodies().x[i].y(), 0.0);
    EXPECT_EQ(w.bodies().v[i].y(), 0.0);
    EXPECT_EQ(w.bodies().w[i].x(), 0.0);
    EXPECT_EQ(w.bodies().w[i].z(), 0.0);
    EXPECT_NE(w.bodies().w[i].y(), 0.0);
  }
}
