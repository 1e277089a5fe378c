#include "scenes/impact.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "common/bouncing.h"
#include "energy.h"
#include "scenes/placement.h"
#include "scenes/sample_io.h"
#include "world.h"

namespace talus {

namespace {

using Clock = std::chrono::steady_clock;

// The early-stop rules (MODEL.md 5.3 verdicts that no later window can change).
constexpr const char* kEarlyStopRule =
    "bounce is final once t' exists and a whole window after it has F_i <= 0 (the boulder was "
    "clear of the medium for t_w: F^ <= 0 <= alpha_cri W for every alpha_cri >= 0); no-bounce is "
    "final once the boulder has rested for two whole windows (|V_boul| < 1e-3 |V_0|, kinetic "
    "energy < 1e-6 of its initial value) with both windows' F_i > 0.5 W";

// Per-step readings the metrics need.
struct Step {
  double t, f_boul, v_boul, z_boul, f_bott;
  double vx;   // horizontal (x) boulder velocity, for the tangential restitution
  double ek;   // boulder kinetic energy (translation and spin), synchronised
};

double bottom_force(const World& w, std::size_t bottom) {
  double f = 0;
  for (const Contact& c : w.contacts().walls)
    if (c.touching() && std::size_t(c.b) == bottom) f += c.force().z();
  return f;
}

bool boulder_touching(const World& w, std::size_t b) {
  const ContactSet& cs = w.contacts();
  for (std::uint32_t k = cs.rev_first[b]; k < cs.rev_first[b + 1]; ++k)
    if (cs.pairs[cs.rev[k]].touching()) return true;
  for (std::uint32_t k = cs.wall_first[b]; k < cs.wall_first[b + 1]; ++k)
    if (cs.walls[k].touching()) return true;
  return false;
}

// Window averages of F_boul from t' on: whole windows only (one partial one if none is whole).
// A step at time t belongs to the window [start, start + t_w) when t < start + t_w - dt / 2.
std::vector<double> window_averages(const std::vector<Step>& steps, double t_prime, double tw,
                                    double dt) {
  std::vector<double> out;
  if (t_prime < 0) return out;
  const std::size_t whole = std::size_t(std::llround(tw / dt));
  double sum = 0, start = t_prime;
  std::size_t n = 0;
  for (const Step& s : steps) {
    if (s.t < t_prime - 0.5 * dt) continue;
    if (s.t >= start + tw - 0.5 * dt) {
      if (n) out.push_back(sum / double(n));
      sum = 0;
      n = 0;
      start += tw;
    }
    sum += s.f_boul;
    ++n;
  }
  if (n && (out.empty() || n + 1 >= whole)) out.push_back(sum / double(n));
  return out;
}

}  // namespace

namespace {

// One impact on a prepared sample, in the sample's own box.
ImpactResult impact_on(const ImpactSpec& spec, const Sample& sample, bool reused,
                       const std::function<void(const Progress&)>& progress,
                       const std::atomic<bool>* cancel) {
  const auto wall0 = Clock::now();
  ImpactResult res;
  res.sample_reused = reused;
  const Medium& m = sample.medium;
  const bool planar = m.dimension == 2;
  const auto impact0 = Clock::now();  // rates and progress count the impact phase only
  res.sample_info = sample;
  res.sample_info.x.clear();
  res.sample_info.r.clear();

  // The impact contact set (MODEL.md 5.2) on the prepared grains.
  Settings settings;
  settings.dimension = m.dimension;
  settings.time_step_factor = spec.time_step_factor;
  settings.threads = spec.threads;
  World w(settings);
  Material grains = spec.contact;
  grains.density = m.density;
  Material rock = spec.contact;
  rock.density = spec.boulder.density;
  const std::uint16_t gm = w.add_material(grains), bm = w.add_material(rock);
  add_sample(w, sample, gm);
  const std::size_t bottom = 0;  // add_box puts the bottom first

  const double bx = spec.boulder.x >= 0 ? spec.boulder.x : m.length / 2;
  const double by = planar ? 0.0 : (spec.boulder.y >= 0 ? spec.boulder.y : m.width / 2);
  const double R = spec.boulder.radius;
  const double z0 = touching_height(w.bodies(), w.grain_count(), bx, by, R, planar);
  const std::size_t b = w.add_boulder(Vec3(bx, by, z0), R, bm);
  const double inc = spec.boulder.incidence_deg * std::numbers::pi / 180;
  const Vec3 v0 = spec.boulder.speed * Vec3(std::sin(inc), 0, -std::cos(inc));
  Bodies& B = w.bodies();
  B.v[b] = v0;
  B.w[b] = spec.boulder.spin;
  if (planar) B.w[b] = Vec3(0, spec.boulder.spin.y(), 0);

  const double dt = w.time_step();
  const double M = B.m[b], g = -settings.gravity.z();
  const double weight = M * g;
  const double ekb0 = 0.5 * M * v0.squaredNorm() + 0.5 * B.inertia(b) * B.w[b].squaredNorm();
  res.dt = dt;
  res.time_step_factor = spec.time_step_factor;
  res.grains = w.grain_count();
  res.length = m.length;
  res.width = planar ? 0.0 : m.width;
  res.early_stop_rule = spec.early_stop ? kEarlyStopRule : "";

  // Interval means of the forces, instantaneous kinematics and energies at each sample.
  const std::uint64_t per_sample = std::max<std::uint64_t>(1, std::llround(spec.series_interval / dt));
  const std::uint64_t max_steps = std::uint64_t(std::ceil(spec.duration / dt));
  std::vector<Step> steps;
  steps.reserve(max_steps + 1);
  double f_bott0 = 0, e_t0 = 0;
  double sum_fb = 0, sum_fbott = 0;
  std::uint64_t in_sample = 0;
  double t_first = -1, t_prime = -1;
  double max_drift = 0;
  double last_progress = 0;
  ImpactMetrics& mt = res.metrics;
  mt.weight = weight;
  // Early-stop state.
  double window_start = -1, window_sum = 0;
  std::uint64_t window_n = 0;
  int rest_windows = 0;

  for (std::uint64_t k = 0; k < max_steps; ++k) {
    if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled("cancelled");
    w.step();
    const double t = w.time() - dt;  // the forces of this step are those of time t
    const double f_boul = B.f[b].z();
    const double v_sync = B.v[b].z() - 0.5 * dt * (B.f[b].z() / M - g);
    const double z = B.x[b].z() - B.v[b].z() * dt;
    const double f_bott = bottom_force(w, bottom);
    if (k == 0) {
      f_bott0 = f_bott;
      e_t0 = measure_energy(w).total();
    }
    const Vec3 v_all = B.v[b] - 0.5 * dt * (B.f[b] / M + settings.gravity);
    const Vec3 w_all = B.w[b] - 0.5 * dt * B.t[b] * B.inv_i[b];
    steps.push_back({t, f_boul, v_sync, z0 - z, f_bott, v_all.x(),
                     0.5 * M * v_all.squaredNorm() + 0.5 * B.inertia(b) * w_all.squaredNorm()});
    if (t_first < 0 && boulder_touching(w, b)) t_first = t;
    if (t_first >= 0 && t_prime < 0 && v_sync > 0) t_prime = t;

    sum_fb += f_boul;
    sum_fbott += f_bott;
    if (++in_sample == per_sample || k + 1 == max_steps) {
      const Energy e = measure_energy(w);
      const double drift = std::abs(e.total() - e_t0) / ekb0;
      max_drift = std::max(max_drift, drift);
      if (!(drift <= spec.energy_tolerance)) {
        std::ostringstream msg;
        msg << "unstable at t = " << t << " s: energy balance drift " << drift * 100
            << " % of the boulder's initial kinetic energy exceeds the tolerance "
            << spec.energy_tolerance * 100 << " % (time_step_factor " << spec.time_step_factor << ")";
        throw Unstable(msg.str());
      }
      const double fb = sum_fb / double(in_sample), fbott = sum_fbott / double(in_sample);
      res.series.rows.push_back({t, fb, v_sync, z0 - z, fbott, fbott - f_bott0, e.ekb, e.ek, e.es,
                                 e.emgh, e.eds, e.edb, e.edt, e.coordination});
      sum_fb = sum_fbott = 0;
      in_sample = 0;
    }

    // Early stop, window by window from t'.
    if (spec.early_stop && t_prime >= 0) {
      if (window_start < 0) window_start = t_prime;
      window_sum += f_boul;
      ++window_n;
      const double ek = 0.5 * M * B.v[b].squaredNorm() + 0.5 * B.inertia(b) * B.w[b].squaredNorm();
      const bool resting = std::abs(v_sync) < 1e-3 * v0.norm() && ek < 1e-6 * ekb0;
      if (!resting) rest_windows = -1;  // this window does not count as rest
      if (t + dt >= window_start + spec.window - 0.5 * dt) {
        const double fi = window_sum / double(window_n);
        if (fi <= 0) {
          res.early_stopped = true;
        } else {
          rest_windows = (rest_windows >= 0 && fi > 0.5 * weight) ? rest_windows + 1 : 0;
          if (rest_windows >= 2) res.early_stopped = true;
        }
        window_start += spec.window;
        window_sum = 0;
        window_n = 0;
        if (rest_windows < 0) rest_windows = 0;
      }
      if (res.early_stopped) {
        if (in_sample) {  // close the open series interval
          const Energy e = measure_energy(w);
          const double fb = sum_fb / double(in_sample), fbott = sum_fbott / double(in_sample);
          res.series.rows.push_back({t, fb, v_sync, z0 - z, fbott, fbott - f_bott0, e.ekb, e.ek,
                                     e.es, e.emgh, e.eds, e.edb, e.edt, e.coordination});
        }
        break;
      }
    }

    const double wall = std::chrono::duration<double>(Clock::now() - impact0).count();
    if (progress && wall - last_progress >= 1.0) {
      last_progress = wall;
      progress({w.time(), w.time() / spec.duration,
                double(B.size()) * double(w.steps()) / std::max(wall, 1e-9), wall});
    }
  }

  // Derived metrics (MODEL.md 5.2).
  const auto& rows = res.series.rows;
  res.simulated = w.time();
  res.steps = w.steps();
  mt.t_first_contact = t_first;
  mt.t_prime = t_prime;
  mt.energy_drift = max_drift;
  std::size_t ipeak = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].f_boul > rows[ipeak].f_boul) ipeak = i;
  if (!rows.empty()) {
    mt.max_f_boul = rows[ipeak].f_boul;
    mt.t_max_f_boul = rows[ipeak].t;
    for (std::size_t i = ipeak + 1; i < rows.size(); ++i)
      if (rows[i].f_boul <= 0) {
        mt.impact_duration = rows[i].t - t_first;
        break;
      }
  }
  for (const Step& s : steps) {
    mt.max_penetration = std::max(mt.max_penetration, s.z_boul);
    if (t_first >= 0 && s.t > t_first) mt.rebound_velocity = std::max(mt.rebound_velocity, s.v_boul);
  }
  if (!steps.empty()) mt.final_penetration = steps.back().z_boul;
  for (const auto& r : rows) mt.max_df_bott = std::max(mt.max_df_bott, r.df_bott);
  mt.amplification = mt.max_f_boul > 0 ? mt.max_df_bott / mt.max_f_boul : 0;
  if (mt.max_df_bott > 0 && t_first >= 0)
    for (const auto& r : rows)
      if (r.df_bott > 0.01 * mt.max_df_bott) {
        mt.wave_arrival = r.t - t_first;
        break;
      }
  const double H = sample.height;
  if (mt.wave_arrival > 0) mt.wave_speed = H / mt.wave_arrival;
  const double L = planar ? m.length : std::min(m.length, m.width);
  mt.lateral_ok = mt.wave_arrival > 0 && mt.impact_duration > 0 &&
                  (L / H) * mt.wave_arrival > mt.impact_duration;
  // Impulse: sum of interval means x interval lengths against M_b dV.
  {
    double impulse = 0, t_prev = -dt;  // the first interval starts at t = 0 - its steps
    std::uint64_t counted = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const std::uint64_t n = (i + 1 < rows.size() || !res.early_stopped)
                                  ? std::min<std::uint64_t>(per_sample, steps.size() - counted)
                                  : steps.size() - counted;
      impulse += (rows[i].f_boul - weight) * double(n) * dt;
      counted += n;
      t_prev = rows[i].t;
    }
    (void)t_prev;
    // V after the last step minus V before the first: half-step velocities bracket the sum.
    const double dv = B.v[b].z() - v0.z();
    mt.impulse_error = std::abs(impulse - M * dv) / (M * v0.norm());
  }
  mt.window_forces = window_averages(steps, t_prime, spec.window, dt);
  mt.bounced = common::local_bounce(t_prime, mt.window_forces, weight, spec.alpha_cri);
  // Restitution at the first rebound: the state of maximum upward velocity after t'.
  if (t_prime >= 0) {
    std::size_t ir = 0;
    for (std::size_t i = 0; i < steps.size(); ++i)
      if (steps[i].t >= t_prime && steps[i].v_boul > steps[ir].v_boul) ir = i;
    const Step& r = steps[ir];
    mt.r_n = -r.v_boul / v0.z();
    mt.r_t = v0.x() != 0 ? r.vx / v0.x() : 0.0;
    mt.r_v = std::hypot(r.vx, r.v_boul) / v0.norm();
    mt.r_e = r.ek / ekb0;
  }
  res.wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double impact_wall = std::chrono::duration<double>(Clock::now() - impact0).count();
  res.particle_steps_per_s = double(B.size()) * double(w.steps()) / std::max(impact_wall, 1e-9);
  return res;
}

// The part of a sample inside a square (2D: a segment) of side L centred on (cx, cy): grains
// lying wholly inside, shifted so the new box starts at 0; its walls stand at the cut.
Sample crop(const Sample& s, double cx, double cy, double L) {
  Sample c = s;
  c.x.clear();
  c.r.clear();
  const bool planar = s.medium.dimension == 2;
  const double x0 = cx - L / 2, y0 = planar ? 0.0 : cy - L / 2;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& p = s.x[i];
    const double r = s.r[i];
    if (p.x() - r < x0 || p.x() + r > x0 + L) continue;
    if (!planar && (p.y() - r < y0 || p.y() + r > y0 + L)) continue;
    c.x.push_back(p - Vec3(x0, y0, 0));
    c.r.push_back(r);
  }
  c.medium.length = L;
  if (!planar) c.medium.width = L;
  return c;
}

}  // namespace

// Automatic lateral extent (fidelity.domain = "auto"): the smallest box that passes the lateral
// boundary check of MODEL.md 5.2, (L/H) t_a > T_imp, i.e. L > c T_imp, with a margin:
//  - first guess L = margin x c x T, with c = sqrt(E_n / rho_g) (within 20 % of the wave speeds
//    measured on the default medium) and T = 1.6 pi sqrt(M_b / k_n) (k_n of a boulder-grain
//    contact of R_m; the measured T_imp of R_b = 2 R_m and of the 1.17 m reference boulder);
//  - when a run fails the check, again with L = max(1.5 L, margin x H T_imp / t_a) from what
//    it measured; the whole sample's box is the upper bound (then the run is the fixed one).
ImpactResult run_impact(const ImpactSpec& spec, SampleStore& samples,
                        const std::function<void(const Progress&)>& progress,
                        const std::atomic<bool>* cancel) {
  if (spec.boulder.radius <= 0) throw std::invalid_argument("boulder/radius: must be positive");
  bool reused = false;
  const Sample& sample = samples.get(spec.medium, spec.deposition, &reused);
  if (!spec.auto_domain) return impact_on(spec, sample, reused, progress, cancel);

  const Medium& m = spec.medium;
  const bool planar = m.dimension == 2;
  const double full = planar ? m.length : std::min(m.length, m.width);
  const double cx = spec.boulder.x >= 0 ? spec.boulder.x : m.length / 2;
  const double cy = planar ? 0.0 : (spec.boulder.y >= 0 ? spec.boulder.y : m.width / 2);
  // Room for the box around the location inside the sample.
  const double room = 2 * std::min({cx, m.length - cx, planar ? full : cy, planar ? full : m.width - cy});
  const double R = spec.boulder.radius;
  const double mass = spec.boulder.density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const double kn = pair_constants(spec.contact, m.mean_radius, spec.contact, R).kn;
  const double c = std::sqrt(spec.contact.normal_modulus / m.density);
  double L = spec.domain_margin * c * 1.6 * std::numbers::pi * std::sqrt(mass / kn);
  L = std::max(L, 2 * R + 10 * m.mean_radius);
  for (int attempt = 1;; ++attempt) {
    if (L >= room) {
      ImpactResult r = impact_on(spec, sample, reused, progress, cancel);
      r.auto_domain = true;
      r.domain_attempts = attempt;
      return r;
    }
    ImpactSpec local = spec;
    local.boulder.x = L / 2;
    local.boulder.y = planar ? -1 : L / 2;
    ImpactResult r = impact_on(local, crop(sample, cx, cy, L), reused, progress, cancel);
    r.auto_domain = true;
    r.domain_attempts = attempt;
    if (r.metrics.lateral_ok) return r;
    double need = 1.5 * L;
    if (r.metrics.wave_arrival > 0 && r.metrics.impact_duration > 0)
      need = std::max(need, spec.domain_margin * r.sample_info.height * r.metrics.impact_duration /
                                r.metrics.wave_arrival);
    L = need;
  }
}

CollisionResult grain_on_boulder(const Medium& m, const Material& contact, double boulder_radius) {
  Settings s;
  s.gravity = Vec3::Zero();
  s.threads = 1;
  World w(s);
  Material mat = contact;
  mat.density = m.density;
  w.add_material(mat);
  const double r = m.mean_radius, gap = 1e-3, v = 1.0;
  const std::size_t grain = w.add_grain(Vec3(0, 0, boulder_radius + r + gap), r);
  const std::size_t boulder = w.add_boulder(Vec3::Zero(), boulder_radius);
  w.bodies().motion[boulder] = Motion::fixed;
  w.bodies().v[grain] = Vec3(0, 0, -v);
  w.set_time_step(1e-3 * w.critical_step().dt);
  auto h = [&] { return w.bodies().x[grain].z() - boulder_radius - r; };
  while (w.bodies().v[grain].z() < 0) w.step();
  while (h() <= 0) w.step();
  const double vout = w.bodies().v[grain].z();
  const double t_out = w.time() - h() / vout;
  CollisionResult c;
  c.measured = t_out - gap / v;
  const PairConstants k = pair_constants(mat, r, mat, boulder_radius);
  c.analytic = std::numbers::pi * std::sqrt(w.bodies().m[grain] / k.kn);
  c.rebound_ratio = vout / v;
  return c;
}

}  // namespace talus
