// talus-engine: the DEM engine's command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "bench.h"
#include "run.h"
#include "study.h"
#include "task.h"
#include "failure.h"
#include "worker.h"

int main(int argc, char** argv) {
  CLI::App app{"talus-engine: DEM simulations of a boulder impacting a granular layer"};
  app.require_subcommand(1);

  talus::BenchOptions bench;
  CLI::App* b = app.add_subcommand("bench", "throughput on the reference impact bed");
  b->add_option("--threads", bench.threads, "thread counts to measure, e.g. 1,2")->delimiter(',');
  b->add_option("--steps", bench.steps, "impact-phase steps per measurement")->check(CLI::PositiveNumber);
  b->add_option("--length", bench.length, "box length and width [m]")->check(CLI::PositiveNumber);
  b->add_option("--height", bench.height, "layer thickness H [m]")->check(CLI::PositiveNumber);
  b->add_option("--cache", bench.cache, "sample cache directory");
  b->add_option("--time-step-factor", bench.time_step_factor, "f in dt = f t_crit")
      ->check(CLI::Range(1e-3, 1.0));
  b->add_option("--skin", bench.skin_per_radius, "Verlet skin per largest grain radius (default: the engine's)")
      ->check(CLI::PositiveNumber);
  b->add_option("--skin-steps", bench.skin_lifetime_steps,
                "a fast body's Verlet margin: its speed times this many steps (0: half the skin for all)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  b->add_option("--export", bench.export_dir, "write grains.txt and scene.json for the peers, then stop");
  b->add_flag("!--no-twisting", bench.twisting,
              "the contact law without its twisting moment (LIGGGHTS has none): for the peers' trajectory check");
  b->add_flag("!--no-moments", bench.moments,
              "the contact law without rolling and twisting moments (spring and Coulomb friction): the law "
              "every peer runs as Talus does");
  CLI::App* bi = b->add_subcommand("impact", "the full reference impact for its first 0.2 s: wall time, rate, metrics");
  bi->add_option("--duration", bench.duration, "simulated time [s]")->check(CLI::PositiveNumber);

  talus::app::RunOptions run;
  CLI::App* r = app.add_subcommand("run", "run one scene file (schemas/scene.schema.json)");
  r->add_option("scene", run.scene, "scene file (JSON)")->required();
  r->add_option("--out", run.out, "output directory (metrics.json, series.csv, ...)")->capture_default_str();
  r->add_option("--cache", run.cache, "sample cache directory")->capture_default_str();
  r->add_option("--threads", run.threads, "threads (overrides run.threads)")->check(CLI::NonNegativeNumber);
  r->add_option("--duration", run.duration, "simulated duration [s] (overrides run.duration)")
      ->check(CLI::PositiveNumber);
  r->add_option("--skin-steps", run.skin_lifetime_steps,
                "a fast body's Verlet margin in the impact: its speed times this many steps (0: half the skin "
                "for all; default: the engine's); the same results, another speed")
      ->check(CLI::NonNegativeNumber);

  talus::app::StudyOptions study;
  CLI::App* st = app.add_subcommand("study", "run a fidelity study (schemas/study.schema.json): variants against the reference");
  st->add_option("study", study.study, "study file (JSON)")->required();
  st->add_option("--out", study.out, "output directory (variants.json, variants.csv, runs/)")->capture_default_str();
  st->add_option("--cache", study.cache, "sample cache directory")->capture_default_str();
  st->add_option("--threads", study.threads, "threads per run (overrides run.threads)")->check(CLI::NonNegativeNumber);

  talus::app::WorkerOptions worker;
  CLI::App* w = app.add_subcommand("worker", "serve the worker protocol on stdin/stdout (SERVICE.md)");
  w->add_option("--cache", worker.cache, "sample cache directory")->capture_default_str();
  w->add_option("--threads", worker.threads, "threads per run (overrides the scenes' run.threads)")
      ->check(CLI::NonNegativeNumber);
  w->add_option("--outputs", worker.outputs, "directory of the jobs' files (analysis.frames: <outputs>/<job>/frames.pvd)");

  talus::app::TaskOptions task;
  CLI::App* t = app.add_subcommand("task", "one task of a job array: a manifest line run, its answer written atomically (Slurm backend)");
  t->add_option("manifest", task.manifest, "manifest (JSON lines: job, attempt, scene)")->required();
  t->add_option("--results", task.results, "directory of the answers (<job>.<attempt>.json)")->required();
  t->add_option("--index", task.index, "manifest line, from 0 (default: $SLURM_ARRAY_TASK_ID)")->check(CLI::NonNegativeNumber);
  t->add_option("--cache", task.cache, "sample cache directory")->capture_default_str();
  t->add_option("--threads", task.threads, "threads (overrides the scene's run.threads)")->check(CLI::NonNegativeNumber);
  t->add_option("--outputs", task.outputs, "directory of the jobs' files (analysis.frames: <outputs>/<job>/frames.pvd)");
  t->add_flag("--prepare", task.prepare, "only prepare the line's sample into the cache (an array's dependency job)");

  CLI11_PARSE(app, argc, argv);
  if (*t) return talus::app::run_task(task);
  if (*r) return talus::app::run_scene_file(run);
  if (*w) return talus::app::run_worker(worker);
  if (*st) return talus::app::run_study_file(study);
  try {
    if (*b && *bi) return talus::run_bench_impact(bench);
    if (*b) return talus::run_bench(bench);
  } catch (...) {
    return talus::app::report_failure(talus::app::current_failure());
  }
  return 0;
}
