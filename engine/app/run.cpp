// `talus-engine run` (run.h): one scene, its files and exit status.
#include "run.h"

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/json_text.h"
#include "common/series.h"
#include "common/triaxial.h"
#include "failure.h"
#include "result_json.h"
#include "scene.h"
#include "scenes/impact.h"
#include "scenes/sample_io.h"
#include "stability.h"

namespace talus::app {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One progress line on stderr at most every second.
class Ticker {
 public:
  bool due() {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < 1.0) return false;
    last_ = now;
    return true;
  }

 private:
  Clock::time_point last_ = Clock::now();
};

int execute(const Scene& scene, const RunOptions& o, const std::string& where) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::fprintf(stderr, "talus-engine run: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
    return 1;
  }
  ImpactSpec spec = scene.spec;
  if (o.threads > 0) spec.threads = spec.deposition.threads = o.threads;
  if (o.skin_lifetime_steps) spec.skin_lifetime_steps = o.skin_lifetime_steps;
  spec.output_dir = o.out;  // frames: DIR/frames.pvd and DIR/frames/
  Ticker deposition_tick, impact_tick;
  spec.deposition.progress = [&](const std::string& phase, double t) {
    if (g_interrupted) throw Cancelled("interrupted while preparing the sample");
    if (deposition_tick.due())
      std::fprintf(stderr, "deposition (%s): t = %.3f s\n", phase.c_str(), t);
  };
  SampleStore samples(o.cache);
  const auto t0 = Clock::now();
  const fs::path out(o.out);

  switch (scene.kind) {
    case SceneKind::impact: {
      const ImpactResult r = run_impact(
          spec, samples,
          [&](const Progress& p) {
            if (impact_tick.due())
              std::fprintf(stderr, "impact: t = %.4f s (%.1f %%), %.3g particle-steps/s, wall %.1f s\n",
                           p.time, 100 * p.fraction, p.particle_steps_per_s, p.wall);
          },
          &g_interrupted);
      const json metrics = {{"kind", "impact"},
                            {"name", scene.name},
                            {"scene", where},
                            {"metrics", metrics_json(r.metrics)},
                            {"run", run_info_json(r)}};
      if (!write_output("run", (out / "metrics.json").string(), metrics.dump(2) + "\n") ||
          !write_output("run", (out / "series.csv").string(), common::series_csv(r.series.rows)))
        return 1;
      // The analyses asked for, compact (frames x parts rows): analysis.json {name, scene, analysis}.
      if (json a = analysis_json(r.analysis); !a.is_null()) {
        const json j = {{"name", scene.name}, {"scene", where}, {"analysis", std::move(a)}};
        if (!write_output("run", (out / "analysis.json").string(), j.dump() + "\n")) return 1;
        std::printf("wrote %s\n", (out / "analysis.json").c_str());
      }
      if (r.analysis.frames && !r.analysis.frames->pvd.empty())
        std::printf("wrote %s (%zu frames for ParaView)\n", (out / r.analysis.frames->pvd).c_str(),
                    r.analysis.frames->files.size());
      const ImpactMetrics& m = r.metrics;
      std::printf("impact: %zu grains, %llu steps (dt = %.3g s), %.3f s simulated%s in %.1f s\n",
                  r.grains, static_cast<unsigned long long>(r.steps), r.dt, r.simulated,
                  r.early_stopped ? (" (early stop: " + r.early_stop_rule + ")").c_str() : "",
                  r.wall);
      std::printf("max F_boul = %.4g N at %.4f s, rebound velocity %.3g m/s, max penetration %.3g m, "
                  "bounced: %s\n",
                  m.max_f_boul, m.t_max_f_boul, m.rebound_velocity, m.max_penetration,
                  m.bounced ? "yes" : "no");
      std::printf("wrote %s and %s\n", (out / "metrics.json").c_str(), (out / "series.csv").c_str());
      break;
    }
    case SceneKind::deposition: {
      bool reused = false;
      const Sample& s = samples.get(spec.medium, spec.deposition, &reused);
      const json j = {{"kind", "deposition"},
                      {"name", scene.name},
                      {"scene", where},
                      {"sample", sample_json(s, reused)},
                      {"wall", seconds_since(t0)}};
      if (!write_output("run", (out / "sample.json").string(), j.dump(2) + "\n")) return 1;
      std::printf("sample: %zu grains, H = %.3f m (target %.3f), porosity %.3f, bulk density %.0f kg/m3, "
                  "coordination %.2f%s\n",
                  s.size(), s.height, s.target, s.porosity, s.bulk_density, s.coordination,
                  reused ? " (reused)" : "");
      std::printf("wrote %s\n", (out / "sample.json").c_str());
      break;
    }
    case SceneKind::triaxial: {
      TriaxialSpec test = scene.triaxial;
      if (o.threads > 0) test.threads = o.threads;
      const TriaxialResult r = run_triaxial(
          test,
          [&](const TriaxialProgress& p) {
            if (impact_tick.due())
              std::fprintf(stderr, "%s: t = %.3f s (%.1f %%), %.3g particle-steps/s\n", p.stage, p.time,
                           100 * p.fraction, p.particle_steps_per_s);
          },
          &g_interrupted);
      const json metrics = triaxial_metrics_json(test, r);
      const json j = {{"kind", common::triaxial::kKind}, {"name", scene.name}, {"scene", where}, {"metrics", metrics},
                      {"run", triaxial_run_json(test, r)}};
      if (!write_output("run", (out / "metrics.json").string(), j.dump(2) + "\n") ||
          !write_output("run", (out / "series.csv").string(), triaxial_series_csv(r)))
        return 1;
      std::printf("triaxial: %d grains at sigma_3 = %.4g Pa, porosity %.3f after compaction (%llu steps), "
                  "%llu steps in all (dt = %.3g s) in %.1f s\n",
                  test.grains, test.confining_pressure, r.compaction.porosity,
                  static_cast<unsigned long long>(r.compaction.steps), static_cast<unsigned long long>(r.steps), r.dt,
                  r.wall);
      std::printf("peak q = %s Pa at eps_1 = %s, peak friction angle %s deg, dilatancy angle %s deg, E_0 = %s Pa, "
                  "max inertial number %.3g, sigma_3 held within %.2f %%%s\n",
                  metrics[common::triaxial::kPeakQ].dump().c_str(), metrics[common::triaxial::kPeakAxialStrain].dump().c_str(),
                  metrics[common::triaxial::kPeakFriction].dump().c_str(), metrics[common::triaxial::kDilatancy].dump().c_str(),
                  metrics[common::triaxial::kYoungModulus].dump().c_str(), r.max_inertial_number, 100 * r.sigma3_max_deviation,
                  metrics["validity"]["ok"].get<bool>() ? "" : " (NOT VALID: see metrics.json validity)");
      std::printf("wrote %s and %s\n", (out / "metrics.json").c_str(), (out / "series.csv").c_str());
      break;
    }
    case SceneKind::collision: {
      const CollisionResult c = grain_on_boulder(spec.medium, spec.contact, spec.boulder.radius);
      const json j = {{"kind", "collision"},
                      {"name", scene.name},
                      {"scene", where},
                      {"boulder_radius", spec.boulder.radius},
                      {"metrics", collision_json(c)}};
      if (!write_output("run", (out / "collision.json").string(), j.dump(2) + "\n")) return 1;
      std::printf("t_c measured = %.6g s, analytic = %.6g s (pi sqrt(m / k_n)), rebound ratio %.4f\n",
                  c.measured, c.analytic, c.rebound_ratio);
      std::printf("wrote %s\n", (out / "collision.json").c_str());
      break;
    }
  }
  return 0;
}

}  // namespace

int run_scene_file(const RunOptions& o) {
  std::ifstream f(o.scene, std::ios::binary);
  if (!f) {
    std::fprintf(stderr, "%s: cannot read the scene file\n", o.scene.c_str());
    return protocol::exit_status(protocol::ErrorCode::invalid_scene);
  }
  std::stringstream text;
  text << f.rdbuf();
  json doc;
  try {
    doc = common::parse_json_text(text.str());
  } catch (const common::JsonTextError& e) {
    std::fprintf(stderr, "%s: not JSON: %s\n", o.scene.c_str(), e.what());
    return protocol::exit_status(protocol::ErrorCode::invalid_scene);
  }
  if (o.duration > 0 && doc.is_object()) {
    if (!doc.contains("run")) doc["run"] = json::object();
    if (doc["run"].is_object()) doc["run"]["duration"] = o.duration;
  }
  Scene scene;
  try {
    scene = parse_scene(doc);
  } catch (const InvalidScene& e) {
    std::fprintf(stderr, "%s: invalid scene (%zu violation%s):\n", o.scene.c_str(), e.violations().size(),
                 e.violations().size() == 1 ? "" : "s");
    for (const Violation& v : e.violations())
      std::fprintf(stderr, "  %s: %s\n", v.pointer.empty() ? "(document)" : v.pointer.c_str(),
                   v.message.c_str());
    return protocol::exit_status(protocol::ErrorCode::invalid_scene);
  }

  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  try {
    return execute(scene, o, o.scene);
  } catch (...) {
    return report_failure(current_failure());
  }
}

}  // namespace talus::app
