// Boulder impacts (MODEL.md 5.2-5.3): physics of a small 3D case, sample reuse, early stop
// against full runs, the automatic domain against the fixed box. The metrics' definitions on
// hand-made series and an analytic wave front: test_impact_metrics.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "helpers.h"
#include "common/bouncing.h"
#include "scenes/auto_domain.h"
#include "scenes/impact.h"
#include "scenes/sample_io.h"

using namespace talus;

namespace {

std::string cache_dir() {
  const std::string d = ::testing::TempDir() + "/talus-impact-cache";
  std::filesystem::create_directories(d);
  return d;
}

ImpactSpec small_case(int dimension, double length, double rb_over_rm, double duration) {
  ImpactSpec s;
  s.medium.dimension = dimension;
  s.medium.length = s.medium.width = length;
  s.deposition.thickness = 10 * s.medium.mean_radius;  // H = 10 R_m
  s.boulder.radius = rb_over_rm * s.medium.mean_radius;
  s.duration = duration;
  s.threads = 2;
  return s;
}

}  // namespace

// R_b = 2 R_m, H = 10 R_m, a 4 m x 4 m box, 0.15 s.
TEST(Impact, SmallCasePhysics) {
  SampleStore store(cache_dir());
  const ImpactSpec spec = small_case(3, 4.0, 2.0, 0.15);
  const ImpactResult r = run_impact(spec, store);
  const ImpactMetrics& m = r.metrics;
  const auto& rows = r.series.rows;
  ASSERT_GT(rows.size(), 100u);
  const double M = r.metrics.weight / 9.81, v0 = spec.boulder.speed;

  // Impulse from the recorded series alone: sum of (F_boul - W) x interval = M_b (V_end - V_0).
  double impulse = 0, t_prev = -r.dt;
  for (const auto& row : rows) {
    impulse += (row.f_boul - m.weight) * (row.t - t_prev);
    t_prev = row.t;
  }
  const double dv = rows.back().v_boul - (-v0);
  EXPECT_NEAR(impulse / (M * dv), 1.0, 0.01) << "impulse check";
  EXPECT_LT(m.impulse_error, 0.01);

  // Energy balance relative to the boulder's initial kinetic energy.
  EXPECT_LT(m.energy_drift, 0.01);
  std::printf("drift %.3g %%, max F_boul %.4g N at %.4f s, T_imp %.4f s, t_a %.4f s, c %.0f m/s\n",
              m.energy_drift * 100, m.max_f_boul, m.t_max_f_boul, m.impact_duration,
              m.wave_arrival, m.wave_speed);

  // Placed just touching: the first contact comes within the first steps.
  EXPECT_GE(m.t_first_contact, 0.0);
  EXPECT_LE(m.t_first_contact, 3 * r.dt);
  EXPECT_GT(m.max_f_boul, m.weight);
  EXPECT_GT(m.impact_duration, 0.0);
  EXPECT_GT(m.max_penetration, 0.0);

  // The bottom feels the impact only after the wave has crossed the layer: no faster than the
  // fastest signal a chain of the stiffest contacts between the lightest grains can carry,
  // c_max = 2 r_max sqrt(2 k_n,max / m_min): a chain's front speed a sqrt(k / m), with a factor
  // sqrt(2) of room for the precursor that runs ahead of a discrete front (the 1 % arrival of
  // the chain in test_impact_metrics.cpp comes at 1.17 times that speed).
  const Medium& md = spec.medium;
  const double kmax = 2 * spec.contact.normal_modulus * md.max_radius() / 2;  // equal large radii
  const double mmin = test::sphere_mass(md.min_radius(), md.density);
  const double c_max = 2 * md.max_radius() * std::sqrt(2 * kmax / mmin);
  ASSERT_GT(m.wave_arrival, 0.0);
  EXPECT_GT(m.wave_arrival, r.sample_info.height / c_max);
  EXPECT_GT(m.max_df_bott, 0.0);
}

// Two impacts at different locations on one sample: it is prepared once.
TEST(Impact, SampleIsPreparedOnceForTwoLocations) {
  SampleStore store;  // memory only
  ImpactSpec a = small_case(2, 6.0, 2.0, 0.02);
  ImpactSpec b = a;
  a.boulder.x = 2.5;
  b.boulder.x = 3.5;
  const ImpactResult ra = run_impact(a, store);
  const ImpactResult rb = run_impact(b, store);
  EXPECT_EQ(store.prepared(), 1u);
  EXPECT_FALSE(ra.sample_reused);
  EXPECT_TRUE(rb.sample_reused);
  EXPECT_EQ(ra.grains, rb.grains);
  EXPECT_NE(ra.metrics.max_f_boul, rb.metrics.max_f_boul);  // really another location
}

// The test set of finished runs for the early-stop rules: each case runs whole (early stop off)
// and early-stopped. Stopping changes neither the verdict, for any alpha_cri in [0, alpha_max]
// (steps of 0.01), nor the metrics it still reports (the same deterministic steps up to the
// stop); what it cannot know is null with the reason.
struct Case {
  double rb, h;             // R_b / R_m, H / R_m
  bool stops;               // expected to stop early
  double length = 8.0;      // the box [m]
  double duration = 1.5;    // [s]
};
class EarlyStop : public ::testing::TestWithParam<Case> {};

TEST_P(EarlyStop, SameVerdictAndMetricsAsTheFullRun) {
  SampleStore store(cache_dir());
  ImpactSpec full = small_case(2, GetParam().length, GetParam().rb, GetParam().duration);
  full.deposition.thickness = GetParam().h * full.medium.mean_radius;
  full.early_stop = false;
  ImpactSpec early = full;
  early.early_stop = true;
  const ImpactResult f = run_impact(full, store);
  const ImpactResult e = run_impact(early, store);
  const ImpactMetrics &mf = f.metrics, &me = e.metrics;
  std::printf("R_b = %g R_m, H = %g R_m: stopped early %d (%s) at %.3f s of %.3f; t' %.3f; bounced %d\n",
              GetParam().rb, GetParam().h, e.early_stopped, e.early_stop_rule.substr(0, 12).c_str(),
              e.simulated, f.simulated, mf.t_prime, mf.bounced);
  for (int i = 0; i <= 20; ++i) {
    const double alpha = 0.01 * i;
    ASSERT_LE(alpha, early.alpha_max + 1e-12);
    EXPECT_EQ(common::local_bounce(me.t_prime, me.window_forces, me.weight, alpha),
              common::local_bounce(mf.t_prime, mf.window_forces, mf.weight, alpha))
        << "alpha_cri " << alpha;
  }
  EXPECT_EQ(me.max_f_boul, mf.max_f_boul);
  EXPECT_EQ(me.t_max_f_boul, mf.t_max_f_boul);
  EXPECT_EQ(me.impact_duration, mf.impact_duration);
  EXPECT_EQ(me.t_prime, mf.t_prime);
  EXPECT_EQ(me.rebound_velocity, mf.rebound_velocity);
  EXPECT_EQ(me.r_n, mf.r_n);
  EXPECT_EQ(me.r_e, mf.r_e);
  EXPECT_EQ(me.max_df_bott, mf.max_df_bott);
  EXPECT_EQ(me.max_penetration, mf.max_penetration);  // the first impact's
  EXPECT_LE(e.simulated, f.simulated);
  EXPECT_FALSE(f.early_stopped);
  EXPECT_EQ(f.stop_rule, StopRule::none);
  EXPECT_EQ(f.early_stop_rule, "");
  ASSERT_TRUE(mf.final_penetration.has_value());
  EXPECT_EQ(e.early_stopped, GetParam().stops);
  if (GetParam().stops) {
    EXPECT_LT(e.simulated, 0.7 * f.simulated);
  }
  // The run names the one rule that fired, and leaves unknown what it could not see.
  if (!e.early_stopped) {
    EXPECT_EQ(e.early_stop_rule, "");
    return;
  }
  ASSERT_NE(e.stop_rule, StopRule::none);
  const bool bounce = e.stop_rule == StopRule::bounce_final;
  EXPECT_EQ(e.early_stop_rule.rfind(bounce ? "bounce final: " : "settled: ", 0), 0u) << e.early_stop_rule;
  EXPECT_EQ(e.early_stop_rule.find(bounce ? "settled" : "bounce final"), std::string::npos) << e.early_stop_rule;
  if (bounce) {
    EXPECT_TRUE(mf.bounced);  // the bounce rule fires on boulders that bounce
  }
  EXPECT_FALSE(me.final_penetration.has_value());
  ASSERT_EQ(me.undefined.count("final_penetration"), 1u);
  if (bounce) {
    // Still in flight when it stopped: the penetration then is not the full run's final one.
    EXPECT_NE(e.series.rows.back().z_boul, *mf.final_penetration);
    EXPECT_NE(me.undefined.at("final_penetration").find("once the bounce verdict was final, before the "
                                                         "boulder came to rest"),
              std::string::npos);
  } else {
    EXPECT_NE(me.undefined.at("final_penetration").find("the settled rule"), std::string::npos);
  }
}

// Small boulders that fly off (the bounce rule), middle ones about the diagram's boundary and
// large ones, 2D, 8 m, 1.5 s; and on the bundled diagram's 20 m bed, 2.5 s, boulders that
// settle in thick layers (the settled rule). R_b 5 R_m on
// H 20 R_m never moves up (no t'): no rule can fire, the run goes to its end.
INSTANTIATE_TEST_SUITE_P(Boulders, EarlyStop,
                         ::testing::Values(Case{1, 10, true}, Case{3, 10, true}, Case{4, 30, true},
                                           Case{5, 20, false}, Case{6, 30, true}, Case{8, 30, true},
                                           Case{8, 15, true}, Case{11, 40, true}, Case{4, 25, true, 20, 2.5},
                                           Case{5, 30, true, 20, 2.5}, Case{6, 40, true, 20, 2.5}),
                         [](const auto& info) {
                           return "Rb" + std::to_string(int(info.param.rb)) + "H" + std::to_string(int(info.param.h)) +
                                  "L" + std::to_string(int(info.param.length));
                         });

// A crop keeps the bed's confinement: a narrow column cut from a deep bed, its edge band held
// where the bed had it (crop), stays at rest under gravity alone. The kinetic energy its free
// grains ever reach stays a tiny fraction of M g R_m (their weight through one mean radius), as
// for a bed at rest (9e-5 measured); a column whose edges lost their neighbours slumps into the
// cut (the same crop with no grain held: 0.04).
TEST(Impact, ACropOfADeepBedStaysAtRest) {
  SampleStore store(cache_dir());
  ImpactSpec spec = small_case(3, 4.0, 1.0, 0.05);
  spec.deposition.thickness = 25 * spec.medium.mean_radius;  // 5 m deep, a 1.2 m wide column
  const Sample& bed = store.get(spec.medium, spec.deposition);
  Sample cut = crop(bed, 2.0, 2.0, 1.2);
  ASSERT_EQ(cut.fixed.size(), cut.size());
  const auto held = std::size_t(std::count(cut.fixed.begin(), cut.fixed.end(), 1));
  ASSERT_GT(held, 0u);
  ASSERT_LT(held, cut.size());
  Settings settings;
  settings.threads = 2;
  World w(settings);
  Material grains = spec.contact;
  grains.density = spec.medium.density;
  w.add_material(grains);
  add_sample(w, cut, 0);
  const Bodies& B = w.bodies();
  double free_mass = 0;
  for (std::size_t i = 0; i < w.grain_count(); ++i)
    if (B.motion[i] == Motion::dynamic) free_mass += B.m[i];
  double most = 0;  // the free grains' largest kinetic energy over the run [J]
  while (w.time() < 0.05) {
    w.step();
    double ek = 0;
    for (std::size_t i = 0; i < w.grain_count(); ++i) ek += 0.5 * B.m[i] * B.v[i].squaredNorm();
    most = std::max(most, ek);
  }
  const double scale = free_mass * 9.81 * spec.medium.mean_radius;
  std::printf("crop of a 5 m deep bed: %zu grains, %zu held; free grains' kinetic energy at most %.3g J, "
              "%.3g of M g R_m\n", cut.size(), held, most, most / scale);
  EXPECT_LT(most, 1e-3 * scale);
}

TEST(Impact, GrainOnBoulderCollisionTime) {
  for (double rb : {0.2, 2.2}) {
    const CollisionResult c = grain_on_boulder(Medium{}, Material::impact(), rb);
    EXPECT_NEAR(c.measured / c.analytic, 1.0, 1e-3);
    EXPECT_NEAR(c.rebound_ratio, 1.0, 1e-3);  // elastic: leaves as fast as it came
  }
}

// fidelity.domain = "auto": a box cut to the wave criterion's extent passes the lateral check,
// holds fewer grains than the fixed box, and gives the fixed box's verdict and peak force.
TEST(Impact, AutoDomainIsSmallerAndAgrees) {
  SampleStore store(cache_dir());
  ImpactSpec fixed = small_case(2, 30.0, 2.0, 0.3);
  fixed.early_stop = false;
  ImpactSpec automatic = fixed;
  automatic.auto_domain = true;
  const ImpactResult f = run_impact(fixed, store);
  const ImpactResult a = run_impact(automatic, store);
  std::printf("auto domain: L = %.2f m of %.2f (%d attempt%s), %zu of %zu grains; lateral %d/%d; "
              "max F_boul %.4g vs %.4g N\n",
              a.length, f.length, a.domain_attempts, a.domain_attempts > 1 ? "s" : "", a.grains,
              f.grains, a.metrics.lateral_ok, f.metrics.lateral_ok, a.metrics.max_f_boul,
              f.metrics.max_f_boul);
  EXPECT_TRUE(a.auto_domain);
  EXPECT_FALSE(f.auto_domain);
  EXPECT_TRUE(a.metrics.lateral_ok);
  EXPECT_LT(a.length, 0.7 * f.length);
  EXPECT_LT(a.grains, f.grains);
  for (double alpha : {0.0, 0.1, 0.2})
    EXPECT_EQ(common::local_bounce(a.metrics.t_prime, a.metrics.window_forces, a.metrics.weight, alpha),
              common::local_bounce(f.metrics.t_prime, f.metrics.window_forces, f.metrics.weight, alpha));
  EXPECT_NEAR(a.metrics.max_f_boul / f.metrics.max_f_boul, 1.0, 0.1);
  // Each box tried is listed, the run's own last: every earlier one failed the check, and the
  // boxes grow.
  ASSERT_EQ(a.domain_boxes.size(), std::size_t(a.domain_attempts));
  EXPECT_DOUBLE_EQ(a.domain_boxes.back().side, a.length);
  EXPECT_EQ(a.domain_boxes.back().grains, a.grains);
  EXPECT_TRUE(a.domain_boxes.back().lateral_ok);
  for (std::size_t i = 0; i + 1 < a.domain_boxes.size(); ++i) {
    EXPECT_FALSE(a.domain_boxes[i].lateral_ok) << i;
    EXPECT_GT(a.domain_boxes[i + 1].side, a.domain_boxes[i].side) << i;
  }
  EXPECT_TRUE(f.domain_boxes.empty());
}
