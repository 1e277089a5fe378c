// The derived metrics of an impact run (impact_metrics.h): one function per metric group, each
// reading the recording only.
#include "scenes/impact_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/bouncing.h"

namespace talus {

namespace {

using Rows = std::vector<common::SeriesRow>;
using Steps = std::vector<BoulderReading>;

// max F_boul, its time, and T_imp: from t_first to the first row after the peak with no force.
void peak_force(const Rows& rows, double t_first, ImpactMetrics& mt) {
  if (rows.empty()) return;
  std::size_t ipeak = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].f_boul > rows[ipeak].f_boul) ipeak = i;
  mt.max_f_boul = rows[ipeak].f_boul;
  mt.t_max_f_boul = rows[ipeak].t;
  for (std::size_t i = ipeak + 1; i < rows.size(); ++i)
    if (rows[i].f_boul <= 0) {
      mt.impact_duration = rows[i].t - t_first;
      return;
    }
}

void penetration_and_rebound(const Steps& steps, double t_first, double rebound_end, ImpactMetrics& mt) {
  for (const BoulderReading& s : steps) {
    if (s.t <= rebound_end) mt.max_penetration = std::max(mt.max_penetration, s.z_boul);
    if (t_first >= 0 && s.t > t_first && s.t <= rebound_end)
      mt.rebound_velocity = std::max(mt.rebound_velocity, s.v_boul);
  }
  if (!steps.empty()) mt.final_penetration = steps.back().z_boul;
}

// The wave under the boulder: max dF_bott, amplification, arrival at the bottom, lateral check.
void bottom_wave(const Rows& rows, double t_first, const ImpactFacts& f, ImpactMetrics& mt) {
  for (const auto& r : rows) mt.max_df_bott = std::max(mt.max_df_bott, r.df_bott);
  mt.amplification = mt.max_f_boul > 0 ? mt.max_df_bott / mt.max_f_boul : 0;
  if (mt.max_df_bott > 0 && t_first >= 0)
    for (const auto& r : rows)
      if (r.df_bott > kWaveArrivalFraction * mt.max_df_bott) {
        mt.wave_arrival = r.t - t_first;
        break;
      }
  const double H = f.height;
  if (mt.wave_arrival > 0) mt.wave_speed = H / mt.wave_arrival;
  mt.lateral_ok = mt.wave_arrival > 0 && mt.impact_duration > 0 &&
                  (f.lateral / H) * mt.wave_arrival > mt.impact_duration;
}

// Why the lateral check failed, with its numbers: the lateral_walls flag's reason.
std::string lateral_reason(const ImpactMetrics& mt, const ImpactFacts& f) {
  std::ostringstream why;
  if (!(mt.wave_arrival > 0))
    why << "no wave arrival at the bottom was measured: the lateral check (L / H) t_a > T_imp "
           "cannot pass";
  else if (!(mt.impact_duration > 0))
    why << "F_boul never returned to zero after its peak (no T_imp): the lateral check "
           "(L / H) t_a > T_imp cannot pass";
  else
    why << "(L / H) t_a = (" << f.lateral << " m / " << f.height << " m) x " << mt.wave_arrival
        << " s = " << f.lateral / f.height * mt.wave_arrival << " s <= T_imp = " << mt.impact_duration
        << " s: the wave reflected by the side walls returns during the impact";
  return why.str();
}

// The series' impulse, each row's mean force times its steps, against M_b dV: V after the last
// step minus V_0, the half-step velocities that bracket the sum.
double impulse_error(const Recording& rec, const ImpactFacts& f) {
  const Rows& rows = rec.rows;
  double impulse = 0;
  std::uint64_t counted = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::uint64_t n = i + 1 < rows.size() ? rec.steps_per_row : rec.steps.size() - counted;
    impulse += (rows[i].f_boul - f.weight) * double(n) * rec.dt;
    counted += n;
  }
  const double dv = rec.v_end - f.v0.z();
  return std::abs(impulse - f.mass * dv) / (f.mass * f.v0.norm());
}

// Restitution at the first rebound: the step of largest upward velocity from t' to its end.
void restitution(const Steps& steps, double t_prime, double rebound_end, const ImpactFacts& f,
                 ImpactMetrics& mt) {
  if (f.v0.x() == 0) {  // a vertical release: V_x / V_0x is 0 / 0, not a measured 0
    mt.r_t = std::numeric_limits<double>::quiet_NaN();
    mt.undefined["r_t"] = "a vertical release (V_0x = 0): the tangential ratio V_x / V_0x is not defined";
  }
  if (t_prime < 0 || steps.empty()) return;
  std::size_t ir = 0;
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (steps[i].t >= t_prime && steps[i].t <= rebound_end && steps[i].v_boul > steps[ir].v_boul) ir = i;
  const BoulderReading& r = steps[ir];
  const Vec3& v0 = f.v0;
  mt.r_n = -r.v_boul / v0.z();
  if (v0.x() != 0) mt.r_t = r.vx / v0.x();
  mt.r_v = std::hypot(r.vx, r.v_boul) / v0.norm();
  mt.r_e = r.ek / f.ekb0;
}

}  // namespace

namespace {

// The windows of F_boul from t': the mean and the time of the last step of each.
struct Window {
  double mean = 0, last = 0;
};

std::vector<Window> windows(const Steps& steps, double t_prime, double tw, double dt) {
  std::vector<Window> out;
  if (t_prime < 0) return out;
  const std::size_t whole = std::size_t(std::llround(tw / dt));
  double sum = 0, start = t_prime, last = 0;
  std::size_t n = 0;
  for (const BoulderReading& s : steps) {
    if (s.t < t_prime - 0.5 * dt) continue;
    if (past_window_end(s.t, start, tw, dt)) {
      if (n) out.push_back({sum / double(n), last});
      sum = 0;
      n = 0;
      start += tw;
    }
    sum += s.f_boul;
    last = s.t;
    ++n;
  }
  if (n && (out.empty() || n + 1 >= whole)) out.push_back({sum / double(n), last});
  return out;
}

}  // namespace

std::vector<double> window_averages(const Steps& steps, double t_prime, double tw, double dt) {
  std::vector<double> out;
  for (const Window& w : windows(steps, t_prime, tw, dt)) out.push_back(w.mean);
  return out;
}

double first_rebound_end(const Steps& steps, double t_prime, double tw, double dt) {
  double end = std::numeric_limits<double>::infinity();
  for (const Window& w : windows(steps, t_prime, tw, dt))
    if (w.mean <= 0) {
      end = w.last;
      break;
    }
  if (t_prime < 0) return end;
  for (const BoulderReading& s : steps)
    if (s.t > t_prime && s.t < end && s.v_boul <= 0) return s.t;
  return end;
}

ImpactMetrics impact_metrics(const Recording& rec, const ImpactFacts& f) {
  ImpactMetrics mt;
  mt.weight = f.weight;
  mt.t_first_contact = rec.t_first;
  mt.t_prime = rec.t_prime;
  mt.energy_drift = rec.energy_drift;
  peak_force(rec.rows, rec.t_first, mt);
  const double rebound_end = first_rebound_end(rec.steps, rec.t_prime, f.window, rec.dt);
  penetration_and_rebound(rec.steps, rec.t_first, rebound_end, mt);
  bottom_wave(rec.rows, rec.t_first, f, mt);
  if (!mt.lateral_ok) mt.validity.push_back({common::kLateralWalls, lateral_reason(mt, f)});
  mt.impulse_error = impulse_error(rec, f);
  mt.window_forces = window_averages(rec.steps, rec.t_prime, f.window, rec.dt);
  mt.bounced = common::local_bounce(rec.t_prime, mt.window_forces, f.weight, f.alpha_cri);
  restitution(rec.steps, rec.t_prime, rebound_end, f, mt);
  return mt;
}

}  // namespace talus
