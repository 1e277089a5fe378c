// `talus-engine bench` (bench.h): throughput on the reference bed, the reference impact.
#include "bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "energy.h"
#include "scenes/impact.h"
#include "scenes/placement.h"
#include "scenes/sample_io.h"
#include "world.h"

namespace talus {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kBoulderRadius = 1.17, kBoulderSpeed = 19.23;

// Whether the run's law has its twisting moment (--no-moments drops it with the rolling one).
bool bench_twisting(const BenchOptions& o) { return o.twisting && o.moments; }

// The reference scene: the settled bed, impact parameters, the boulder touching its centre.
World impact_world(const Sample& bed, int threads, const BenchOptions& o) {
  Settings s;
  s.threads = threads;
  s.time_step_factor = o.time_step_factor;
  if (o.skin_per_radius > 0) s.skin = o.skin_per_radius * bed.medium.max_radius();
  s.skin_lifetime_steps = o.skin_lifetime_steps;
  World w(s);
  Material m = Material::impact();
  m.twisting = bench_twisting(o);
  if (!o.moments) m.rolling_stiffness = 0;  // k_b = k_tw = 0: no moment (stiffness.cpp)
  w.add_material(m);
  add_sample(w, bed, 0);
  const double cx = bed.medium.length / 2, cy = bed.medium.width / 2;
  const std::size_t b = w.add_boulder(
      Vec3(cx, cy, touching_height(w.bodies(), w.grain_count(), cx, cy, kBoulderRadius, false)),
      kBoulderRadius);
  w.bodies().v[b] = Vec3(0, 0, -kBoulderSpeed);
  return w;
}

void export_scene(const std::string& dir, const Sample& bed, World& w, unsigned steps) {
  std::filesystem::create_directories(dir);
  std::ofstream g(dir + "/grains.txt");
  char line[128];
  for (std::size_t i = 0; i < bed.size(); ++i) {
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g\n", bed.x[i].x(), bed.x[i].y(),
                  bed.x[i].z(), bed.r[i]);
    g << line;
  }
  const Material m = Material::impact();
  const std::size_t b = w.bodies().size() - 1;
  nlohmann::json j = {
      {"length", bed.medium.length}, {"width", bed.medium.width}, {"height", bed.height},
      {"boulder", {{"x", w.bodies().x[b].x()}, {"y", w.bodies().x[b].y()}, {"z", w.bodies().x[b].z()},
                   {"radius", kBoulderRadius}, {"vz", -kBoulderSpeed}}},
      {"density", m.density}, {"normal_modulus", m.normal_modulus},
      {"stiffness_ratio", m.stiffness_ratio}, {"friction_deg", m.friction_deg},
      {"rolling_stiffness", m.rolling_stiffness}, {"rolling_limit", m.rolling_limit},
      {"gravity", 9.81}, {"dt", w.time_step()}, {"steps", steps}};
  std::ofstream(dir + "/scene.json") << j.dump(2) << "\n";
  std::printf("exported %zu grains and the scene to %s\n", bed.size(), dir.c_str());
}

// The machine a figure was measured on: host, CPU, logical cores, load (it may be shared).
std::string machine() {
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  std::string cpu = "?", line;
  std::ifstream info("/proc/cpuinfo");
  while (std::getline(info, line))
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  std::string load = "?";
  std::ifstream("/proc/loadavg") >> load;
  return std::string(host) + ", " + cpu + ", " + std::to_string(std::thread::hardware_concurrency()) +
         " logical cores, 1-min load average " + load + " at the end";
}

// The reference impact with every analysis at its defaults (energy propagation, force chains)
// against without, in `pairs` alternating runs (the first without is the bench's own): the
// smallest wall of each, and each analysis' own measuring time inside the runs with them, which
// a shared machine's load moves far less than it moves whole walls.
void analysis_cost(const ImpactSpec& plain, SampleStore& store, double first_wall, int pairs) {
  ImpactSpec with = plain;
  with.analysis.energy_propagation.emplace();
  with.analysis.force_chains.emplace();
  with.analysis.frames.emplace();
  with.output_dir = (std::filesystem::temp_directory_path() / "talus-bench-frames").string();
  double best_plain = first_wall, best_with = 1e300, own_ep = 0, own_fc = 0, own_fr = 0, walls = 0;
  std::size_t frames = 0, parts = 0, chain_frames = 0, chains = 0, files = 0, bytes = 0;
  for (int k = 0; k < pairs; ++k) {
    const ImpactResult r = run_impact(with, store);
    const EnergyPropagation& ep = *r.analysis.energy_propagation;
    const ForceChains& fc = *r.analysis.force_chains;
    const FramesWritten& fr = *r.analysis.frames;
    best_with = std::min(best_with, r.wall);
    frames = ep.frames.size();
    parts = ep.parts.size();
    chain_frames = fc.frames.size();
    chains = fc.chains.size();
    files = fr.files.size();
    bytes = 0;
    for (const FrameFile& f : fr.files) bytes += f.bytes;
    own_ep += ep.seconds;
    own_fc += fc.seconds;
    own_fr += fr.seconds;
    walls += r.wall;
    std::printf("  with the analyses: wall %.2f s, of which energy propagation %.3f s, force chains %.3f s, "
                "frames %.3f s\n", r.wall, ep.seconds, fc.seconds, fr.seconds);
    if (k + 1 < pairs) {
      const double w = run_impact(plain, store).wall;
      best_plain = std::min(best_plain, w);
      std::printf("  without: wall %.2f s\n", w);
    }
  }
  const double rest = walls - own_ep - own_fc - own_fr;
  std::printf("analysis cost: energy propagation (interval %g s: %zu frames x %zu parts) %.3f s, +%.2f %% over the "
              "rest; force chains (interval %g s: %zu frames, %zu chains) %.3f s, +%.2f %%; frames for ParaView "
              "(interval %g s: %zu files, %.1f MB, in %s) %.3f s, +%.2f %%; of %.2f s of wall in the runs with "
              "them; smallest wall %.2f s with, %.2f s without (%+.1f %%, %d runs each)\n",
              EnergyPropagationSpec{}.interval, frames, parts, own_ep, 100 * own_ep / rest, ForceChainSpec{}.interval,
              chain_frames, chains, own_fc, 100 * own_fc / rest, FrameSpec{}.interval, files, double(bytes) / 1e6,
              with.output_dir.c_str(), own_fr, 100 * own_fr / rest, walls, best_with, best_plain,
              100 * (best_with / best_plain - 1), pairs);
  std::printf("machine: %s\n", machine().c_str());
}

}  // namespace

int run_bench(const BenchOptions& o) {
  Medium m;
  m.length = m.width = o.length;
  DepositionOptions d;
  d.thickness = o.height;
  d.progress = [](const std::string& phase, double t) {
    static int k = 0;
    if (++k % 50 == 0) std::fprintf(stderr, "  deposition %s: t = %.2f s\n", phase.c_str(), t);
  };
  const auto t0 = Clock::now();
  bool reused = false;
  SampleStore samples(o.cache);
  const Sample& bed = samples.get(m, d, &reused);
  std::printf("bed: %zu grains, %g x %g m, H = %.3f m (target %g), porosity %.3f, coordination %.2f\n",
              bed.size(), m.length, m.width, bed.height, o.height, bed.porosity, bed.coordination);
  if (reused)
    std::printf("deposition: reused from %s (%.2f s to load)\n", o.cache.c_str(), seconds_since(t0));
  else
    std::printf("deposition: %.1f s wall, %.2f s simulated, %llu steps\n", seconds_since(t0),
                bed.settle_time, (unsigned long long)bed.steps);

  if (!o.export_dir.empty()) {
    World w = impact_world(bed, 1, o);
    export_scene(o.export_dir, bed, w, o.steps);
    return 0;
  }
  for (int threads : o.threads) {
    World w = impact_world(bed, threads, o);
    w.step();  // first lists, untimed
    const auto t1 = Clock::now();
    w.run(o.steps);
    const double wall = seconds_since(t1);
    const double rate = double(w.bodies().size()) * o.steps / wall;
    const Energy e = measure_energy(w);
    std::printf("threads=%d: %.3g particle-steps/s (%u steps in %.2f s), dt = %.4g s, "
                "f = %g, %zu contacts, %zu list rebuilds, boulder vz = %.2f m/s\n",
                threads, rate, o.steps, wall, w.time_step(), o.time_step_factor, e.contacts, w.rebuilds(),
                w.bodies().v.back().z());
    std::printf("bytes per grain: %.0f (bodies and contact lists)\n",
                double(w.bytes()) / double(w.grain_count()));
    std::printf("result threads=%d particle_steps_per_s=%.6g wall_s=%.4f twisting=%s rolling=%s "
                "boulder_z=%.6g boulder_vz=%.6g\n",
                threads, rate, wall, bench_twisting(o) ? "on" : "off", o.moments ? "on" : "off",
                w.bodies().x.back().z(), w.bodies().v.back().z());
  }
  return 0;
}

int run_bench_impact(const BenchOptions& o) {
  ImpactSpec spec;
  spec.medium.length = spec.medium.width = o.length;
  spec.deposition.thickness = o.height;
  spec.boulder.radius = kBoulderRadius;
  spec.boulder.speed = kBoulderSpeed;
  spec.duration = o.duration;
  spec.early_stop = false;
  spec.threads = o.threads.empty() ? 0 : o.threads.back();
  SampleStore store(o.cache);
  const ImpactResult r = run_impact(spec, store);
  const ImpactMetrics& m = r.metrics;
  std::printf("reference impact: %zu grains, H = %.3f m, R_b = %g m at %g m/s, %d threads\n", r.grains,
              r.sample_info.height, kBoulderRadius, kBoulderSpeed, spec.threads);
  std::printf("sample: %s\n", r.sample_reused ? "reused from the cache" : "deposited now");
  std::printf("simulated %.3f s in %llu steps of %.4g s (f = %g): wall %.2f s, %.3g particle-steps/s\n",
              r.simulated, (unsigned long long)r.steps, r.dt, r.time_step_factor, r.wall,
              r.particle_steps_per_s);
  std::printf("max F_boul %.4g N at %.4f s; T_imp %.4f s; max penetration %.3f m\n", m.max_f_boul,
              m.t_max_f_boul, m.impact_duration, m.max_penetration);
  std::printf("rebound velocity %.3f m/s; t' %.4f s; R_n %.3f, R_E %.3f\n", m.rebound_velocity,
              m.t_prime, m.r_n, m.r_e);
  std::printf("max dF_bott %.4g N (amplification %.3f); wave arrival %.4f s, speed %.0f m/s; "
              "lateral boundaries %s\n",
              m.max_df_bott, m.amplification, m.wave_arrival, m.wave_speed,
              m.lateral_ok ? "late enough" : "too close");
  std::printf("energy drift %.3f %% of E_kb0; impulse check %.2g\n", m.energy_drift * 100,
              m.impulse_error);
  if (o.analysis_pairs > 0) analysis_cost(spec, store, r.wall, o.analysis_pairs);
  return 0;
}

}  // namespace talus
