// The impact run (impact.h): set up the world, then step while recording the series
// (series_recorder.h) and the analyses asked for (energy_propagation.h) until the duration or an
// early-stop rule (early_stop.h) ends it, measure (impact_metrics.h); with the automatic domain,
// on boxes chosen by auto_domain.h. Also the grain-on-boulder collision check (MODEL.md 5.5).
#include "scenes/impact.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "scenes/auto_domain.h"
#include "scenes/early_stop.h"
#include "scenes/placement.h"
#include "scenes/sample_io.h"
#include "scenes/series_recorder.h"
#include "world.h"

namespace talus {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The boulder as released: body index, first-contact height, velocity, kinetic energy.
struct Release {
  std::size_t body = 0;
  double z0 = 0;
  Vec3 v0 = Vec3::Zero();
  double ekb0 = 0;
};

// The impact contact set (MODEL.md 5.2) on the prepared grains, in the sample's box.
World impact_world(const ImpactSpec& spec, const Sample& sample) {
  Settings settings;
  settings.dimension = sample.medium.dimension;
  settings.time_step_factor = spec.time_step_factor;
  settings.threads = spec.threads;
  if (spec.skin_lifetime_steps) settings.skin_lifetime_steps = *spec.skin_lifetime_steps;
  World w(settings);
  Material grains = spec.contact;
  grains.density = sample.medium.density;
  w.add_material(grains);
  add_sample(w, sample, 0);
  return w;
}

// The boulder just touching the highest grain under the location, moving at the scene's speed
// and incidence, with its spin (2D: about y only).
Release release_boulder(World& w, const ImpactSpec& spec, const Medium& m) {
  const bool planar = m.dimension == 2;
  Material rock = spec.contact;
  rock.density = spec.boulder.density;
  const std::uint16_t material = w.add_material(rock);
  const double bx = spec.boulder.x >= 0 ? spec.boulder.x : m.length / 2;
  const double by = planar ? 0.0 : (spec.boulder.y >= 0 ? spec.boulder.y : m.width / 2);
  const double R = spec.boulder.radius;
  Release r;
  r.z0 = touching_height(w.bodies(), w.grain_count(), bx, by, R, planar);
  r.body = w.add_boulder(Vec3(bx, by, r.z0), R, material);
  const double inc = spec.boulder.incidence_deg * std::numbers::pi / 180;
  r.v0 = spec.boulder.speed * Vec3(std::sin(inc), 0, -std::cos(inc));
  Bodies& B = w.bodies();
  B.v[r.body] = r.v0;
  B.w[r.body] = planar ? Vec3(0, spec.boulder.spin.y(), 0) : spec.boulder.spin;
  r.ekb0 = 0.5 * B.m[r.body] * r.v0.squaredNorm() +
           0.5 * B.inertia(r.body) * B.w[r.body].squaredNorm();
  return r;
}

// Progress at most every second of wall time, counted from the start of the impact phase.
class ProgressTicker {
 public:
  ProgressTicker(const std::function<void(const Progress&)>& report, double duration)
      : report_(report), duration_(duration) {}
  // The first tick reports at once (the impact has begun: its sample is prepared), with the
  // rate unknown (0); then one a second.
  void tick(const World& w) {
    const double wall = seconds_since(start_);
    if (!report_ || (started_ && wall - last_ < 1.0)) return;
    const double rate = started_ ? double(w.bodies().size()) * double(w.steps()) / std::max(wall, 1e-9) : 0.0;
    started_ = true;
    last_ = wall;
    report_({w.time(), w.time() / duration_, rate, wall});
  }

 private:
  const std::function<void(const Progress&)>& report_;
  double duration_;
  Clock::time_point start_ = Clock::now();
  double last_ = 0;
  bool started_ = false;
};

// What the run was, before it runs: box, grains, step, the sample (positions dropped).
ImpactResult describe_run(const ImpactSpec& spec, const Sample& sample, bool reused, World& w) {
  ImpactResult res;
  res.sample_reused = reused;
  res.sample_info = sample;
  res.sample_info.x.clear();
  res.sample_info.r.clear();
  res.sample_info.fixed.clear();  // a crop's per-grain flags go with its positions
  res.dt = w.time_step();
  res.time_step_factor = spec.time_step_factor;
  res.grains = w.grain_count();
  res.length = sample.medium.length;
  res.width = sample.medium.dimension == 2 ? 0.0 : sample.medium.width;
  return res;
}

ImpactFacts impact_facts(const ImpactSpec& spec, const Sample& sample, const World& w,
                         const Release& boulder) {
  const Medium& m = sample.medium;
  ImpactFacts f;
  f.mass = w.bodies().m[boulder.body];
  f.weight = f.mass * -w.settings().gravity.z();
  f.v0 = boulder.v0;
  f.ekb0 = boulder.ekb0;
  f.height = sample.height;
  // Between the walls, or, in a crop, between the fixed bands that reflect the wave as walls do.
  f.lateral = (m.dimension == 2 ? m.length : std::min(m.length, m.width)) - 2 * sample.fixed_band;
  f.window = spec.window;
  f.alpha_cri = spec.alpha_cri;
  return f;
}

RecorderSetup recorder_setup(const ImpactSpec& spec, const Release& boulder, double dt,
                             std::uint64_t max_steps) {
  return {.boulder = boulder.body,
          .bottom = 0,  // add_box puts the bottom first
          .dt = dt,
          .z0 = boulder.z0,
          .ekb0 = boulder.ekb0,
          .series_interval = spec.series_interval,
          .energy_tolerance = spec.energy_tolerance,
          .time_step_factor = spec.time_step_factor,
          .max_steps = max_steps};
}

// The boulder's lowest point at release, where it first touches the layer: the analyses' p.
Vec3 impact_point(const World& w, const Release& boulder) {
  return w.bodies().x[boulder.body] - Vec3(0, 0, w.bodies().r[boulder.body]);
}

// MODEL.md 5.6: crowns around the impact point, reaching the farthest
// corner of the box the run uses (bottom to the boulder's top; 2D: the x-z rectangle); the
// scene's energy propagation options, or their defaults (the frames' part ids).
Crowns crowns(const ImpactSpec& spec, const Medium& box, const World& w, const Release& boulder) {
  const EnergyPropagationSpec ep = spec.analysis.energy_propagation.value_or(EnergyPropagationSpec{});
  const double R = w.bodies().r[boulder.body];
  const Vec3 p = impact_point(w, boulder);
  const bool planar = box.dimension == 2;
  double reach = 0;
  for (double x : {0.0, box.length})
    for (double y : {0.0, planar ? 0.0 : box.width})
      for (double z : {0.0, boulder.z0 + R}) reach = std::max(reach, (Vec3(x, y, z) - p).norm());
  return Crowns(p, ep.crown_thickness_rm * box.mean_radius, ep.cone_half_angle_deg, reach);
}

std::optional<EnergyPropagationRecorder> energy_propagation(const ImpactSpec& spec, const Medium& box,
                                                            const World& w, const Release& boulder,
                                                            double dt) {
  const std::optional<EnergyPropagationSpec>& ep = spec.analysis.energy_propagation;
  if (!ep) return std::nullopt;
  return EnergyPropagationRecorder(*ep, crowns(spec, box, w, boulder), dt);
}

// Frames for ParaView into the run's output directory; none can be written without one (the
// result says so).
struct Frames {
  std::unique_ptr<FrameFiles> files;  // where the recorder's sink writes: a stable address
  std::optional<FrameRecorder> recorder;
  FramesWritten written;
};

Frames frames(const ImpactSpec& spec, const Medium& box, const World& w, const Release& boulder, double dt) {
  Frames f;
  if (!spec.analysis.frames) return f;
  f.written.interval = spec.analysis.frames->interval;
  f.written.bodies = w.bodies().size();
  if (spec.output_dir.empty()) {
    f.written.reason = "no output directory: frames are written by `talus-engine run --out DIR` and by workers "
                       "given --outputs DIR";
    return f;
  }
  f.files = std::make_unique<FrameFiles>(spec.output_dir);
  const double theta_c = spec.analysis.force_chains.value_or(ForceChainSpec{}).theta_c_deg;
  FrameFiles* files = f.files.get();
  f.recorder.emplace(*spec.analysis.frames, crowns(spec, box, w, boulder), theta_c, dt,
                     [files](const Snapshot& s) { files->write(s); });
  return f;
}

// MODEL.md 5.7: the cone under the boulder from the same point, down to the bottom.
std::optional<ForceChainRecorder> force_chains(const ImpactSpec& spec, const Medium& box, const World& w,
                                               const Release& boulder, double dt) {
  const std::optional<ForceChainSpec>& fc = spec.analysis.force_chains;
  if (!fc) return std::nullopt;
  const Vec3 p = impact_point(w, boulder);
  return ForceChainRecorder(*fc, Cone{.apex = p, .height = std::max(p.z(), 0.0), .planar = box.dimension == 2}, dt);
}

EarlyStop early_stop(const ImpactSpec& spec, double dt, const ImpactFacts& facts) {
  return EarlyStop({.window = spec.window,
                    .dt = dt,
                    .weight = facts.weight,
                    .alpha_max = spec.alpha_max,
                    .g = facts.weight / facts.mass});
}

// One impact on a prepared sample, in the sample's own box: record, decide to stop, measure.
ImpactResult impact_on(const ImpactSpec& spec, const Sample& sample, bool reused,
                       const std::function<void(const Progress&)>& progress,
                       const std::atomic<bool>* cancel) {
  const auto start = Clock::now();
  World w = impact_world(spec, sample);
  const Release boulder = release_boulder(w, spec, sample.medium);
  ImpactResult res = describe_run(spec, sample, reused, w);
  const ImpactFacts facts = impact_facts(spec, sample, w, boulder);
  const std::uint64_t max_steps = std::uint64_t(std::ceil(spec.duration / res.dt));
  SeriesRecorder recorder(recorder_setup(spec, boulder, res.dt, max_steps));
  std::optional<EarlyStop> stop;
  if (spec.early_stop) stop = early_stop(spec, res.dt, facts);
  std::optional<EnergyPropagationRecorder> propagation =
      energy_propagation(spec, sample.medium, w, boulder, res.dt);
  std::optional<ForceChainRecorder> chains = force_chains(spec, sample.medium, w, boulder, res.dt);
  Frames pictures = frames(spec, sample.medium, w, boulder, res.dt);
  ProgressTicker ticker(progress, spec.duration);

  for (std::uint64_t k = 0; k < max_steps; ++k) {
    if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled("cancelled");
    w.step();
    const bool last = k + 1 == max_steps;
    const BoulderReading& s = recorder.record(w, last);
    if (propagation) propagation->record(w, last);
    if (chains) chains->record(w, last);
    if (pictures.recorder) pictures.recorder->record(w, last);
    if (stop && recorder.t_prime() >= 0 &&
        stop->observe(recorder.t_prime(), s.t, s.f_boul, s.v_boul)) {
      res.early_stopped = true;
      res.stop_rule = stop->fired();
      break;
    }
    ticker.tick(w);
  }

  Recording recording = recorder.finish(w);
  if (propagation) res.analysis.energy_propagation = propagation->finish(w);
  if (chains) res.analysis.force_chains = chains->finish(w);
  if (spec.analysis.frames) {
    if (pictures.recorder) {
      pictures.recorder->finish(w);
      pictures.written.pvd = FrameFiles::kPvd;
      pictures.written.files = pictures.files->files();
      pictures.written.seconds = pictures.recorder->seconds();
    }
    res.analysis.frames = std::move(pictures.written);
  }
  res.metrics = impact_metrics(recording, facts);
  res.early_stop_rule = rule_text(res.stop_rule);
  hide_unknowable(res.stop_rule, w.time(), res.metrics);
  res.series.rows = std::move(recording.rows);
  res.simulated = w.time();
  res.steps = w.steps();
  res.list_rebuilds = w.rebuilds();
  res.wall = seconds_since(start);
  res.particle_steps_per_s = double(w.bodies().size()) * double(w.steps()) / std::max(res.wall, 1e-9);
  return res;
}

}  // namespace

ImpactResult run_impact(const ImpactSpec& spec, SampleStore& samples,
                        const std::function<void(const Progress&)>& progress,
                        const std::atomic<bool>* cancel) {
  if (spec.boulder.radius <= 0) throw std::invalid_argument("boulder/radius: must be positive");
  bool reused = false;
  const Sample& sample = samples.get(spec.medium, spec.deposition, &reused);
  const ImpactInBox in_box = [&](const ImpactSpec& s, const Sample& box) {
    return impact_on(s, box, reused, progress, cancel);
  };
  return spec.auto_domain ? run_in_auto_domain(spec, sample, in_box) : in_box(spec, sample);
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
