// The pieces of an impact run against facts worked out by hand: the derived metrics of MODEL.md
// 5.2 on a hand-made series, the early-stop rules on hand-made readings, and the arrival of a
// pulse at the far end of a straight chain of grains against the chain's analytic front.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.h"
#include "scenes/early_stop.h"
#include "scenes/impact_metrics.h"
#include "scenes/series_recorder.h"

using namespace talus;
using namespace talus::test;

namespace {

// A hand-made run: dt = 1 ms, 61 steps (t_k = k ms, k = 0..60), 2 steps per series row, so 31
// rows, the last one holding step 60 alone. The boulder first touches at 6 ms and moves up from
// 13 ms on: three rows lie before t_first and three more before t'.
//
//   step k     F_boul [N]          V_boul [m/s]              Z_boul [m]
//   0-5        0                   -2 + 0.15 k               0.01 k
//   6-15       2000 2000 4000 6000 -2 + 0.15 k up to k = 12; 0.01 k up to k = 14;
//              9000 7000 3000 3000 then 0.5, 0.8, 0.9        then 0.14 - 0.02 (k - 14)
//              1000 0              (k = 13, 14, 15)
//   16-39      0                   0.9 - 0.05 (k - 15)
//   40-60      500                 (same)
//
// V_x = 0.5 m/s and E_kb = 100 J everywhere but at k = 15: 0.3 m/s and 45 J. The rows' dF_bott
// is 0 but for rows 4-8 (t = 9, 11, 13, 15, 17 ms): 100, 300, 5000, 20000, 12000 N.
// M_b = 100 kg, W = 1000 N, V_0 = (0.5, 0, -2) m/s, E_kb0 = 212.5 J, V after the last step
// -2.085 m/s, H = 1 m, t_w = 10 ms.
constexpr double kDt = 1e-3;

double force(int k) {
  static const double pulse[] = {2000, 2000, 4000, 6000, 9000, 7000, 3000, 3000, 1000, 0};
  if (k >= 6 && k <= 15) return pulse[k - 6];
  return k >= 40 ? 500 : 0;
}

double velocity(int k) {
  if (k <= 12) return -2 + 0.15 * k;
  if (k == 13) return 0.5;
  if (k == 14) return 0.8;
  return 0.9 - 0.05 * (k - 15);
}

Recording hand_made() {
  Recording rec;
  rec.dt = kDt;
  rec.steps_per_row = 2;
  rec.t_first = 0.006;
  rec.t_prime = 0.013;
  rec.v_end = -2.085;
  rec.energy_drift = 0.001;
  for (int k = 0; k <= 60; ++k) {
    BoulderReading s;
    s.t = k * kDt;
    s.f_boul = force(k);
    s.v_boul = velocity(k);
    s.z_boul = k <= 14 ? 0.01 * k : 0.14 - 0.02 * (k - 14);
    s.vx = k == 15 ? 0.3 : 0.5;
    s.ek = k == 15 ? 45 : 100;
    rec.steps.push_back(s);
  }
  // Row means of F_boul worked out from the table: rows 0-2 0, then 2000, 5000, 8000, 3000,
  // 500, rows 8-19 0, rows 20-30 500.
  const double row_force[] = {0, 0, 0, 2000, 5000, 8000, 3000, 500};
  const double row_df[] = {0, 0, 0, 0, 100, 300, 5000, 20000, 12000};
  for (int j = 0; j <= 30; ++j) {
    common::SeriesRow r;
    r.t = std::min(2 * j + 1, 60) * kDt;
    r.f_boul = j < 8 ? row_force[j] : j < 20 ? 0 : 500;
    r.df_bott = j < 9 ? row_df[j] : 0;
    rec.rows.push_back(r);
  }
  return rec;
}

ImpactFacts hand_made_facts(double lateral) {
  ImpactFacts f;
  f.mass = 100;
  f.weight = 1000;
  f.v0 = Vec3(0.5, 0, -2);
  f.ekb0 = 0.5 * 100 * (0.25 + 4);
  f.height = 1;
  f.lateral = lateral;
  f.window = 0.01;
  f.alpha_cri = 0.2;
  return f;
}

}  // namespace

TEST(ImpactMetrics, HandMadeSeries) {
  const ImpactMetrics m = impact_metrics(hand_made(), hand_made_facts(3));
  // The peak is the largest row (interval mean), not the largest step (9000 N at 10 ms).
  EXPECT_DOUBLE_EQ(m.max_f_boul, 8000);
  EXPECT_DOUBLE_EQ(m.t_max_f_boul, 0.011);
  // T_imp: from t_first (6 ms) to the first row after the peak with no force (row 8, 17 ms),
  // not to the zero rows before the contact.
  EXPECT_DOUBLE_EQ(m.t_first_contact, 0.006);
  EXPECT_NEAR(m.impact_duration, 0.011, 1e-15);
  EXPECT_DOUBLE_EQ(m.max_penetration, 0.14);
  ASSERT_TRUE(m.final_penetration.has_value());
  EXPECT_NEAR(*m.final_penetration, 0.14 - 0.02 * 46, 1e-15);
  EXPECT_TRUE(m.undefined.empty());
  EXPECT_DOUBLE_EQ(m.rebound_velocity, 0.9);
  // Bottom: 20000 N at most; 1 % of it is 200 N, first exceeded at row 5 (11 ms): t_a = 5 ms.
  EXPECT_DOUBLE_EQ(m.max_df_bott, 20000);
  EXPECT_DOUBLE_EQ(m.amplification, 2.5);
  EXPECT_NEAR(m.wave_arrival, 0.005, 1e-15);
  EXPECT_NEAR(m.wave_speed, 200, 1e-9);
  // Lateral check: (L / H) t_a = 15 ms > T_imp = 11 ms with L = 3 m, 10 ms < 11 ms with 2 m.
  // A failed check is the validity flag lateral_walls, its reason the same numbers.
  EXPECT_TRUE(m.lateral_ok);
  EXPECT_TRUE(m.validity.empty());
  const ImpactMetrics close = impact_metrics(hand_made(), hand_made_facts(2));
  EXPECT_FALSE(close.lateral_ok);
  ASSERT_EQ(close.validity.size(), 1u);
  EXPECT_EQ(close.validity[0].name, "lateral_walls");
  EXPECT_NE(close.validity[0].reason.find("= 0.01 s <= T_imp = 0.011 s"), std::string::npos)
      << close.validity[0].reason;
  // Impulse: the steps' forces sum to 47 500 N ms, the weight over 61 ms is 61 000 N ms:
  // -13.5 N s, against M_b dV = 100 (-2.085 + 2) = -8.5 N s: 5 N s off, over M_b |V_0|.
  EXPECT_NEAR(m.impulse_error, 5 / (100 * std::sqrt(4.25)), 1e-12);
  // Windows of 10 steps from t' (k = 13): k 13-22 hold 3000 + 1000, k 23-32 nothing, k 33-42
  // three steps of 500, k 43-52 ten; k 53-60 (8 steps) is no whole window.
  ASSERT_EQ(m.window_forces.size(), 4u);
  EXPECT_NEAR(m.window_forces[0], 400, 1e-9);
  EXPECT_NEAR(m.window_forces[1], 0, 1e-9);
  EXPECT_NEAR(m.window_forces[2], 150, 1e-9);
  EXPECT_NEAR(m.window_forces[3], 500, 1e-9);
  EXPECT_DOUBLE_EQ(m.t_prime, 0.013);
  EXPECT_TRUE(m.bounced);  // the empty window: 0 <= 0.2 W
  // Restitution at the largest upward velocity from t' (k = 15).
  EXPECT_DOUBLE_EQ(m.r_n, 0.45);
  EXPECT_DOUBLE_EQ(m.r_t, 0.6);
  EXPECT_NEAR(m.r_v, std::sqrt(0.9 / 4.25), 1e-15);
  EXPECT_DOUBLE_EQ(m.r_e, 45 / 212.5);
  EXPECT_DOUBLE_EQ(m.energy_drift, 0.001);
  EXPECT_DOUBLE_EQ(m.weight, 1000);
}

TEST(ImpactMetrics, NoReboundNoBounceInputs) {
  Recording rec = hand_made();
  rec.t_prime = -1;
  for (BoulderReading& s : rec.steps) s.v_boul = -1;
  const ImpactMetrics m = impact_metrics(rec, hand_made_facts(3));
  EXPECT_TRUE(m.window_forces.empty());
  EXPECT_FALSE(m.bounced);
  EXPECT_EQ(m.r_n, 0.0);
  EXPECT_EQ(m.rebound_velocity, 0.0);  // never upward after the first contact
}

// A vertical release has no tangential ratio: r_t is undefined (null in the result) with the
// reason, rebound or not, while the other ratios keep their values.
TEST(ImpactMetrics, VerticalReleaseLeavesTheTangentialRatioUndefined) {
  ImpactFacts f = hand_made_facts(3);
  f.v0 = Vec3(0, 0, -2);
  const ImpactMetrics m = impact_metrics(hand_made(), f);
  EXPECT_TRUE(std::isnan(m.r_t));
  ASSERT_TRUE(m.undefined.count("r_t"));
  EXPECT_NE(m.undefined.at("r_t").find("V_0x = 0"), std::string::npos);
  EXPECT_DOUBLE_EQ(m.r_n, 0.9 / 2);
}

// The first rebound ends with the first window after t' clear of the medium (F_i <= 0): here
// k 23-32 (t' at k = 13, t_w = 10 steps), or when the boulder falls back (V_boul <= 0) if that
// comes first. A grain striking the boulder later (V_boul 2 m/s at k = 45) is not the layer's
// rebound; with neither a clear window nor a fall the whole run counts.
TEST(ImpactMetrics, FirstReboundEndsWithTheFirstClearWindowOrTheFall) {
  Recording rec = hand_made();
  rec.steps[45].v_boul = 2.0;
  EXPECT_DOUBLE_EQ(first_rebound_end(rec.steps, rec.t_prime, 0.01, kDt), 0.032);
  const ImpactMetrics m = impact_metrics(rec, hand_made_facts(3));
  EXPECT_DOUBLE_EQ(m.rebound_velocity, 0.9);  // k = 15
  EXPECT_DOUBLE_EQ(m.r_n, 0.9 / 2);

  // Never clear: the first rebound ends when the boulder falls back, V_boul <= 0 at k = 33.
  for (int k = 16; k < 40; ++k) rec.steps[std::size_t(k)].f_boul = 10;
  EXPECT_DOUBLE_EQ(first_rebound_end(rec.steps, rec.t_prime, 0.01, kDt), 0.033);
  const ImpactMetrics fell = impact_metrics(rec, hand_made_facts(3));
  EXPECT_DOUBLE_EQ(fell.rebound_velocity, 0.9);
  // Never clear and never falling back: the whole run is the first rebound.
  for (auto& s : rec.steps)
    if (s.t > rec.t_prime) s.v_boul = std::max(s.v_boul, 0.01);
  EXPECT_TRUE(std::isinf(first_rebound_end(rec.steps, rec.t_prime, 0.01, kDt)));
  const ImpactMetrics whole = impact_metrics(rec, hand_made_facts(3));
  EXPECT_DOUBLE_EQ(whole.rebound_velocity, 2.0);
  EXPECT_DOUBLE_EQ(whole.r_n, 2.0 / 2);
}

// A last window short of whole by one step counts; by two, it does not.
TEST(ImpactMetrics, LastWindowCountsWhenShortByOneStep) {
  Recording rec = hand_made();  // windows from k = 13; the fifth would be k 53-62
  EXPECT_EQ(window_averages(rec.steps, rec.t_prime, 0.01, kDt).size(), 4u);  // k 53-60: 8 steps
  BoulderReading s = rec.steps.back();
  s.t = 61 * kDt;
  rec.steps.push_back(s);
  const std::vector<double> f = window_averages(rec.steps, rec.t_prime, 0.01, kDt);
  ASSERT_EQ(f.size(), 5u);  // k 53-61: 9 steps
  EXPECT_NEAR(f[4], 500, 1e-9);
}

namespace {

constexpr double kG = 9.81;

// Readings of 1 ms steps from t' = 0 fed to the rules (t_w = 10 ms, W = 1000 N, alpha_max =
// 0.2 unless given: v_hop = 0.8 g t_w / 2 = 0.03924 m/s): the step at which they first say
// "final", or -1.
template <class Reading>
int first_final(int steps, Reading reading, double alpha_max = 0.2) {
  EarlyStop stop({.window = 0.01, .dt = kDt, .weight = 1000, .alpha_max = alpha_max, .g = kG});
  for (int k = 0; k < steps; ++k) {
    double f = 0, v = 0;
    reading(k, f, v);
    if (stop.observe(0.0, k * kDt, f, v)) return k;
  }
  return -1;
}

}  // namespace

TEST(ImpactEarlyStop, BounceIsFinalAfterAWholeWindowWithoutForce) {
  // In contact for the first 5 ms, then clear: window 1 (k 0-9) has force, window 2 none.
  EXPECT_EQ(first_final(50, [](int k, double& f, double& v) {
              f = k < 5 ? 5000 : 0;
              v = 3;
            }),
            19);
}

// The bound the settled rule rests on, from Newton's law alone: M dV/dt = F_boul - W, so over a
// window F_i = W + M (V_end - V_start) / t_w, and F_i <= alpha W needs |V| >= v_hop =
// (1 - alpha) g t_w / 2 at one end. Checked on boulders driven by random forces, integrated
// step by step independently of the rule.
TEST(ImpactEarlyStop, AWindowOfLowForceNeedsTheHopSpeedAtOneEnd) {
  const double M = 100, W = M * kG, tw = 0.05, dt = 1e-4, alpha = 0.2;
  const double v_hop = hop_speed(alpha, kG, tw);
  EXPECT_NEAR(v_hop, 0.8 * kG * tw / 2, 1e-15);
  EXPECT_EQ(hop_speed(1.0, kG, tw), 0.0);
  std::uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  int low = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double v = (uniform() - 0.5) * 1.0, sum = 0;
    const double v_start = v, contact = uniform();  // the fraction of steps in contact
    const int n = int(std::lround(tw / dt));
    for (int k = 0; k < n; ++k) {
      const double f = uniform() < contact ? 2.5 * W * uniform() : 0.0;
      sum += f;
      v += (f - W) / M * dt;
    }
    const double fi = sum / n;
    if (fi <= alpha * W) {
      ++low;
      EXPECT_GE(std::max(std::abs(v_start), std::abs(v)), v_hop * (1 - 1e-12)) << trial;
    }
  }
  EXPECT_GT(low, 50);  // the law was put to the test
}

TEST(ImpactEarlyStop, TheVerdictIsFinalAfterThreeSettledWindowsOnceTheReboundIsOver) {
  // Rebounding at t' (0.5 m/s), falling back at k = 1, then below v_hop with F_i = W: window 1
  // (k 0-9) saw the rebound, windows 2 to 4 are settled.
  auto settling = [](double load, double v_late) {
    return [load, v_late](int k, double& f, double& v) {
      f = load;
      v = k == 0 ? 0.5 : v_late;
    };
  };
  EXPECT_EQ(first_final(50, settling(1000, -0.01)), 39);
  EXPECT_EQ(first_final(50, [](int k, double& f, double& v) {  // jiggling below v_hop
              f = 1000;
              v = k == 0 ? 0.5 : (k % 2 ? -0.03 : 0.03);
            }),
            39);
  EXPECT_EQ(first_final(50, settling(1000, -0.05)), -1);  // above v_hop: still able to hop
  EXPECT_EQ(first_final(50, settling(150, -0.01)), -1);   // F_i <= alpha_max W: not carried
  EXPECT_EQ(first_final(50, settling(1000, -0.01), 1.0), -1);  // alpha_max 1: v_hop = 0
  // Still rising slowly: the first rebound is not over, whatever the speed.
  EXPECT_EQ(first_final(50, [](int, double& f, double& v) {
              f = 1000;
              v = 0.01;
            }),
            -1);
  // One step above v_hop in window 3: the count starts again at window 4.
  EXPECT_EQ(first_final(80, [](int k, double& f, double& v) {
              f = 1000;
              v = k == 0 ? 0.5 : (k == 25 ? 0.05 : -0.01);
            }),
            59);
  // A larger alpha_max lowers v_hop: 0.5 gives 0.5 g t_w / 2 = 0.0245 m/s.
  EXPECT_EQ(first_final(50, settling(1000, -0.03), 0.5), -1);
  EXPECT_EQ(first_final(50, settling(1000, -0.02), 0.5), 39);
}

// The run learns which rule fired, reports that rule's text alone, and leaves unknown what it
// could not see: the final penetration, after the bounce rule (the boulder in flight) and after
// the settled rule (the boulder may still creep).
TEST(ImpactEarlyStop, TheRuleThatFiredIsNamedAndWhatItHidesIsSaid) {
  auto fired = [](double f, double v_late) {
    EarlyStop stop({.window = 0.01, .dt = kDt, .weight = 1000, .alpha_max = 0.2, .g = kG});
    EXPECT_EQ(stop.fired(), StopRule::none);
    for (int k = 0; k < 50; ++k)
      if (stop.observe(0.0, k * kDt, f, k == 0 ? 1.0 : v_late)) break;
    return stop.fired();
  };
  EXPECT_EQ(fired(0, 3), StopRule::bounce_final);        // clear of the medium, flying up
  EXPECT_EQ(fired(1000, -1e-3), StopRule::settled);      // carried, settled
  EXPECT_EQ(fired(150, -1e-3), StopRule::none);          // not carried: no rule
  const std::string bounce = rule_text(StopRule::bounce_final), settled = rule_text(StopRule::settled);
  EXPECT_EQ(bounce.rfind("bounce final: ", 0), 0u);
  EXPECT_EQ(bounce.find("v_hop"), std::string::npos) << bounce;
  EXPECT_EQ(settled.rfind("settled: ", 0), 0u);
  EXPECT_NE(settled.find("three whole windows"), std::string::npos) << settled;  // kSettledWindows
  EXPECT_EQ(kSettledWindows, 3);
  EXPECT_EQ(settled.find("F_i <= 0"), std::string::npos) << settled;
  EXPECT_EQ(std::string(rule_text(StopRule::none)), "");

  ImpactMetrics m;
  m.final_penetration = 0.3;
  m.max_penetration = 0.35;
  hide_unknowable(StopRule::none, 0.5, m);  // the whole run: everything is known
  EXPECT_EQ(m.final_penetration, std::optional<double>(0.3));
  EXPECT_TRUE(m.undefined.empty());
  hide_unknowable(StopRule::bounce_final, 0.25, m);
  EXPECT_FALSE(m.final_penetration.has_value());
  EXPECT_EQ(m.max_penetration, 0.35);
  EXPECT_EQ(m.undefined.at("final_penetration"),
            "the run stopped at t = 0.25 s once the bounce verdict was final, before the boulder came to rest");
  ImpactMetrics s;
  s.max_penetration = 0.35;
  hide_unknowable(StopRule::settled, 1.5, s);
  EXPECT_FALSE(s.final_penetration.has_value());
  EXPECT_EQ(s.max_penetration, 0.35);  // the first impact's: known
  EXPECT_NE(s.undefined.at("final_penetration").find("t = 1.5 s"), std::string::npos);
  EXPECT_NE(s.undefined.at("final_penetration").find("creep"), std::string::npos);
}

// A pulse down a straight chain: N equal grains (radius r, mass m) in a column on the bottom
// wall, each contact and the wall a linear spring of the same k = 2 E r r / (r + r) = E r
// (MODEL.md 2), no gravity; the top grain, taken as the "boulder", starts down at 1 m/s.
// In a linear chain the force of the n-th spring from the struck end follows J_2n(2 w0 t),
// w0 = sqrt(k / m) (Schroedinger, 1914): the front crosses one spring per 1 / w0 (the speed
// 2 r w0 of long waves), with a precursor ahead of it: near x = v, J_v(x) is
// (2 / v)^(1/3) Ai((2 / v)^(1/3) (v - x)), and Ai falls to 1 % of its peak at 3.11. Across the
// N springs to the wall (v = 2 N) the 1 % arrival is t_a w0 = N - 1.557 N^(1/3): 25.2 for
// N = 30, not the continuum's 30. The tolerance, 5 % of N, covers the asymptotic's error at
// this N and the doubling of the force at the wall, which sets the 1 % level. The same chain
// integrated apart (chain_front.py: unilateral springs, a 20 times finer step) gives 25.66,
// which the engine must match to within its step's resolution of the 1 % crossing.
TEST(ImpactMetrics, WaveArrivalDownAChainOfGrains) {
  const int N = 30;
  const double r = 0.2, v = 1.0;
  World w = make_world(Material::impact());
  w.add_wall(Wall{Vec3::Zero(), Vec3::UnitZ(), 0, false, "bottom"});
  for (int i = 0; i + 1 < N; ++i) w.add_grain(Vec3(0, 0, r + 2 * r * i), r);
  const double z0 = r + 2 * r * (N - 1);
  const std::size_t top = w.add_boulder(Vec3(0, 0, z0), r);
  w.bodies().v[top] = Vec3(0, 0, -v);
  const double m = sphere_mass(r), k = Material::impact().normal_modulus * r;
  const double w0 = std::sqrt(k / m);
  w.set_time_step(0.01 / w0);

  const std::uint64_t steps = std::uint64_t(1.3 * N / w0 / w.time_step());
  SeriesRecorder recorder({.boulder = top,
                           .bottom = 0,
                           .dt = w.time_step(),
                           .z0 = z0,
                           .ekb0 = 0.5 * m * v * v,
                           .series_interval = w.time_step(),
                           .energy_tolerance = 0.01,  // elastic: the guard must stay quiet
                           .time_step_factor = 0,
                           .max_steps = steps});
  for (std::uint64_t s = 0; s < steps; ++s) {
    w.step();
    recorder.record(w, s + 1 == steps);
  }
  ImpactFacts facts;
  facts.mass = m;
  facts.v0 = Vec3(0, 0, -v);
  facts.ekb0 = 0.5 * m * v * v;
  facts.height = 2 * r * N;
  facts.lateral = 1;
  facts.window = 0.05;
  const Recording rec = recorder.finish(w);
  ASSERT_EQ(rec.rows.size(), steps);
  const ImpactMetrics mt = impact_metrics(rec, facts);
  const double expected = N - 1.557 * std::cbrt(double(N));
  std::printf("chain of %d: t_a w0 = %.3f (Airy estimate %.3f, continuum %d)\n", N,
              mt.wave_arrival * w0, expected, N);
  EXPECT_LT(mt.t_first_contact, 2.5 * w.time_step());
  ASSERT_GT(mt.wave_arrival, 0.0);
  EXPECT_NEAR(mt.wave_arrival * w0, expected, 0.05 * N);
  EXPECT_NEAR(mt.wave_arrival * w0, 25.66, 0.05);
}
