// Energy bookkeeping of MODEL.md 4 (issue test 5) and the resting boulder (issue test 12).
#include <gtest/gtest.h>

#include "helpers.h"
#include "scenes/deposition.h"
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

// Low friction (the deposition set): the balance closes to well under 0.5 %.
TEST(Energy, BalanceOfAFallingPileWithoutDamping) {
  const Drift d = run_pile(Material::deposition(), 0.2, 1.5);
  EXPECT_LT(d.end.emgh, 0.6 * d.e0.emgh);  // the pile really fell and collided
  EXPECT_GT(d.end.eds, 0.3 * (d.e0.emgh - d.end.emgh));
  EXPECT_LT(d.worst, 0.005) << "E_t drift relative to the initial mechanical energy";
  std::printf("deposition set: drift %.3g %%\n", d.worst * 100);
}

// Friction 45 deg with rolling resistance: contacts mostly stick, and the incremental shear and
// rolling springs (rotated with the frame, MODEL.md 2) leak energy at first order in dt. The
// drift is reported; here it must at least shrink with the step.
TEST(Energy, FrictionAndRollingDriftShrinksWithTheStep) {
  const Drift coarse = run_pile(Material::impact(), 0.2, 1.0);
  const Drift fine = run_pile(Material::impact(), 0.05, 1.0);
  EXPECT_GT(coarse.end.edb + coarse.end.edt, 0.0);
  EXPECT_LT(fine.worst, 0.75 * coarse.worst);
  std::printf("impact set: drift %.3g %% at f = 0.2, %.3g %% at f = 0.05\n", coarse.worst * 100,
              fine.worst * 100);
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

// Test 12: a boulder of 11 R_m resting on a small frictional bed stays at rest over 1 s.
TEST(Energy, LargeBoulderRestsOnSmallBed) {
  Medium m;
  m.length = m.width = 6.0;
  DepositionOptions o;
  o.thickness = 1.2;  // 6 R_m
  o.threads = 2;
  const Sample bed = deposit(m, o);
  Settings s;
  s.threads = 2;
  World w(s);
  w.add_material(Material::impact());
  add_sample(w, bed, 0);
  const double R = 11 * m.mean_radius;
  const std::size_t b = w.add_boulder(
      Vec3(3.0, 3.0, touching_height(w.bodies(), w.grain_count(), 3.0, 3.0, R, false)), R);
  // Let it come to rest on the bed (damping allowed while preparing), then none.
  w.set_newton_damping(0.3);
  while (w.time() < 3.0) w.step();
  w.set_newton_damping(0);
  w.step();
  const Vec3 x0 = w.bodies().x[b];
  const double v0 = w.bodies().v[b].norm();  // residual rocking when damping stops
  const Energy e0 = measure_energy(w);
  const double weight_scale = w.bodies().m[b] * 9.81 * R;
  double vmax = 0;
  const double t0 = w.time();
  while (w.time() < t0 + 1.0) {
    w.step();
    vmax = std::max(vmax, w.bodies().v[b].norm());
  }
  const Energy e1 = measure_energy(w);
  // It rocks elastically in its seat (no viscous damping), but neither speeds up nor walks away,
  // and the integrator pumps no energy in.
  EXPECT_LT(vmax, 0.01) << "boulder speed [m/s]";
  EXPECT_LT((w.bodies().x[b] - x0).norm(), R / 400) << "boulder creep [m]";
  EXPECT_LT(e1.total() - e0.total(), 1e-6 * weight_scale) << "energy gained [J]";
  std::printf("boulder on %zu grains: speed %.3g m/s at rest, max %.3g m/s, creep %.3g m, dE_t %.3g J\n",
              bed.size(), v0, vmax, (w.bodies().x[b] - x0).norm(), e1.total() - e0.total());
}
