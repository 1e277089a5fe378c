// One job of the worker (job_runner.h).
#include "job_runner.h"

#include <chrono>

#include "common/protocol.h"
#include "common/series.h"
#include "failure.h"
#include "result_json.h"
#include "scenes/impact.h"
#include "scenes/sample_io.h"
#include "worker_channel.h"

namespace talus::app {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The result message's metrics, series and run info for each kind of scene.
void fill_result(json& reply, const Scene& scene, const ImpactSpec& spec, SampleStore& samples,
                 const JobProgress& progress, const std::atomic<bool>& cancel, Clock::time_point t0) {
  const json no_series = {{"columns", json::array()}, {"rows", json::array()}};
  const std::size_t rejected_before = samples.rejected();  // a cache file this run refuses is said in its result
  switch (scene.kind) {
    case SceneKind::impact: {
      const ImpactResult r = run_impact(
          spec, samples,
          [&](const Progress& p) { progress(protocol::kPhaseImpact, p.time, p.fraction, p.particle_steps_per_s); },
          &cancel);
      reply["metrics"] = metrics_json(r.metrics);
      reply["series"] = common::series_json(r.series.rows);
      reply["run"] = run_info_json(r);
      if (json a = analysis_json(r.analysis); !a.is_null()) reply["analysis"] = std::move(a);
      if (samples.rejected() > rejected_before) reply["run"]["sample"][protocol::kRejectedCacheFile] = samples.last_rejected();
      break;
    }
    case SceneKind::deposition: {
      bool reused = false;
      const Sample& s = samples.get(spec.medium, spec.deposition, &reused);
      reply["metrics"] = sample_json(s, reused);
      if (samples.rejected() > rejected_before) reply["metrics"][protocol::kRejectedCacheFile] = samples.last_rejected();
      reply["series"] = no_series;
      reply["run"] = {{"wall", seconds_since(t0)}};
      break;
    }
    case SceneKind::triaxial: {
      TriaxialSpec test = scene.triaxial;
      test.threads = spec.threads;  // with the worker's thread count
      const TriaxialResult r = run_triaxial(
          test,
          [&](const TriaxialProgress& p) { progress(p.stage, p.time, p.fraction, p.particle_steps_per_s); }, &cancel);
      reply["metrics"] = triaxial_metrics_json(test, r);
      reply["series"] = triaxial_series_json(r);
      reply["run"] = triaxial_run_json(test, r);
      break;
    }
    case SceneKind::collision: {
      const CollisionResult c = grain_on_boulder(spec.medium, spec.contact, spec.boulder.radius);
      reply["metrics"] = collision_json(c);
      reply["series"] = no_series;
      reply["run"] = {{"wall", seconds_since(t0)}};
      break;
    }
  }
}

}  // namespace

json run_job(const std::string& id, const Scene& scene, int threads, const std::string& output_dir,
             SampleStore& samples, const JobProgress& progress, const std::atomic<bool>& cancel) {
  const auto t0 = Clock::now();
  try {
    ImpactSpec spec = scene.spec;
    if (threads > 0) spec.threads = spec.deposition.threads = threads;
    spec.output_dir = output_dir;
    spec.deposition.progress = [&](const std::string&, double t) {
      if (cancel) throw Cancelled("cancelled while preparing the sample");
      progress(protocol::kPhaseDeposition, t, 0, 0);
    };
    json reply = {{"type", protocol::kResult}, {"job", id}, {"kind", kind_name(scene.kind)}};
    fill_result(reply, scene, spec, samples, progress, cancel, t0);
    return reply;
  } catch (...) {
    const Failure f = current_failure();
    return error_message(id, f.code, f.message);
  }
}

std::string job_output_dir(const std::string& outputs, const std::string& wire_id) {
  const std::string job = wire_id.substr(0, wire_id.find('#'));
  if (outputs.empty() || job.empty() || job == "." || job == ".." || job.find('/') != std::string::npos) return "";
  return outputs + "/" + job;
}

}  // namespace talus::app
