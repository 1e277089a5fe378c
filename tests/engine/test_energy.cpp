// Energy bookkeeping of MODEL.md 4 (issue test 5) and the resting boulder (issue test 12).
#include <gtest/gtest.h>

#include "helpers.h"
#include "scenes/placement.h"

using namespace talus;
using namespace talus::test;

namespace {
// 1000 grains falling as a loose cloud (10 layers) onto the bottom of a 6 m box.
World falling_pile(double damping, const Material& mat = Material::impact(), double f = 0.2) {
  Settings s;
  s.threads = 2;
  s.newton_damping = damping;
  s.time_step_factor = f;
  World w(s);
  w.add_material(mat);
  Medium m;
  m.length = m.width = 3.0;
  m.seed = 3;
  RadiusLaw radius(m);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  const double spacing = 0.6;
  for (int k = 0; k < 1000; ++k) {
    const int ix = k % 10, iy = (k / 10) % 10, iz = k / 100;
    w.add_grain(Vec3((ix + 0.5) * spacing + jitter(radius.rng()),
                     (iy + 0.5) * spacing + jitter(radius.rng()), 0.4 + iz * spacing),
                radius());
  }
  w.add_box(10 * spacing, 10 * spacing);
  return w;
}
struct Drift {
  double worst;  // max |E_t - E_t0| over the run, relative to the initial mechanical energy
  Energy e0, end;
};

Drift run_pile(const Material& mat, double f, double duration) {
  World w = falling_pile(0, mat, f);
  w.step();
  Drift d{0, measure_energy(w), {}};
  const double scale = d.e0.ek + d.e0.emgh;
  while (w.time() < duration) {
    w.run(100);
    d.end = measure_energy(w);
    d.worst = std::max(d.worst, std::abs(d.end.total() - d.e0.total()) / scale);
  }
  return d;
}
}  // namespace

// Issue test 5: friction 45 deg and rolling resistance (the impact set), no damping: the pile
// falls up to 6 m, collides, slides, rolls and comes to rest; E_t stays within 0.5 % of the
// initial mechanical energy.
TEST(Energy, BalanceOfAFallingPileWithoutDamping) {
  const Drift d = run_pile(Material::impact(), 0.2, 2.0);
  EXPECT_LT(d.end.emgh, 0.6 * d.e0.emgh);  // the pile really fell and collided
  EXPECT_GT(d.end.eds, 0.3 * (d.e0.emgh - d.end.emgh));
  EXPECT_GT(d.end.edb + d.end.edt, 0.05 * d.end.eds);
  EXPECT_LT(d.worst, 0.005) << "E_t drift relative to the initial mechanical energy";
  std::printf("impact set: drift %.3g %%\n", d.worst * 100);
}

// And with low friction (the deposition set), where most contacts slide: measured 1.0 % at
// f = 0.2 (the onset estimate of contact.h slightly over-books fast sliding contacts).
TEST(Energy, BalanceWithLowFriction) {
  const Drift d = run_pile(Material::deposition(), 0.2, 1.5);
  EXPECT_GT(d.end.eds, 0.3 * (d.e0.emgh - d.end.emgh));
  EXPECT_LT(d.worst, 0.015);
  std::printf("deposition set: drift %.3g %%\n", d.worst * 100);
}

// Newton damping removes energy that E_d does not count, so E_t decreases: expected.
TEST(Energy, NewtonDampingLowersTheBalance) {
  World w = falling_pile(0.3);
  w.step();
  const Energy e0 = measure_energy(w);
  while (w.time() < 1.0) w.run(100);
  const Energy e = measure_energy(w);
  EXPECT_LT(e.total(), e0.total() - 0.05 * (e0.emgh + e0.ek));
}

TEST(Energy, RegionsAddUp) {
  World w = falling_pile(0);
  while (w.time() < 1.0) w.run(100);
  const Energy all = measure_energy(w);
  const Energy low = measure_energy(w, [](const Vec3& p) { return p.z() < 1.0; });
  const Energy high = measure_energy(w, [](const Vec3& p) { return !(p.z() < 1.0); });
  EXPECT_NEAR(low.ek + high.ek, all.ek, 1e-9 * all.ek);
  EXPECT_NEAR(low.es + high.es, all.es, 1e-9 * all.es);
  EXPECT_NEAR(low.ed() + high.ed(), all.ed(), 1e-9 * all.ed());
  EXPECT_EQ(low.contacts + high.contacts, all.contacts);
  EXPECT_EQ(low.grains + high.grains, all.grains);
  EXPECT_GT(low.grains, 0u);
  EXPECT_GT(high.grains, 0u);
}

// Test 12: a boulder of 11 R_m resting on a small frictional bed (one layer of 12 x 12 grains
// of R_m in a square lattice, filling its box, the boulder centred between four of them) stays
// at rest: mass ratio ~1300, and the integrator neither creeps nor gains energy over 1 s.
TEST(Energy, LargeBoulderRestsOnSmallBed) {
  Settings s;
  s.threads = 2;
  World w(s);
  w.add_material(Material::impact());
  const int n = 12;
  const double rm = 0.2, R = 11 * rm;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) w.add_grain(Vec3(rm + 2 * rm * i, rm + 2 * rm * j, rm), rm);
  w.add_box(2 * rm * n, 2 * rm * n);
  const double c = rm * n;
  const std::size_t b =
      w.add_boulder(Vec3(c, c, touching_height(w.bodies(), w.grain_count(), c, c, R, false)), R);
  w.set_newton_damping(0.3);  // let it sink into its seat (damping allowed while preparing)
  while (w.time() < 1.0) w.step();
  w.set_newton_damping(0);
  w.step();
  const Vec3 x0 = w.bodies().x[b];
  const Energy e0 = measure_energy(w);
  const double weight_scale = w.bodies().m[b] * 9.81 * R;
  double vmax = 0, lateral = 0;
  const double t0 = w.time();
  while (w.time() < t0 + 1.0) {
    w.step();
    vmax = std::max(vmax, w.bodies().v[b].norm());
    lateral = std::max(lateral, std::hypot(w.bodies().x[b].x() - c, w.bodies().x[b].y() - c));
  }
  const Energy e1 = measure_energy(w);
  // What remains is the elastic ringing of its seat (no viscous damping), of about a millimetre.
  EXPECT_LT(vmax, 0.05) << "boulder speed [m/s]";
  EXPECT_LT((w.bodies().x[b] - x0).norm(), 2e-3) << "boulder displacement [m]";
  EXPECT_LT(lateral, 1e-4) << "lateral creep [m]";
  EXPECT_LT(std::abs(e1.total() - e0.total()), 1e-8 * weight_scale) << "energy change [J]";
  std::printf("boulder on %zu grains: max speed %.3g m/s, displacement %.3g m, lateral %.3g m, "
              "dE_t %.3g J of M g R = %.3g J\n",
              w.grain_count(), vmax, (w.bodies().x[b] - x0).norm(), lateral,
              e1.total() - e0.total(), weight_scale);
}
