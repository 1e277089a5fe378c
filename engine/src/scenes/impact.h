// Boulder impact on a prepared layer (MODEL.md 5.2-5.3): the scene, its result, and the run
// (impact.cpp: the driver; series_recorder, early_stop, impact_metrics, auto_domain: its steps;
// the analyses a scene may ask for: energy_propagation, force_chain_recorder, frame_recorder).
// Also the grain-on-boulder collision
// check of MODEL.md 5.5.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/series.h"
#include "material.h"
#include "scenes/deposition.h"
#include "scenes/energy_propagation.h"
#include "scenes/force_chain_recorder.h"
#include "scenes/frame_files.h"
#include "scenes/frame_recorder.h"
#include "scenes/impact_metrics.h"
#include "scenes/stop_rule.h"
#include "vec.h"

namespace talus {

class SampleStore;

struct BoulderSpec {
  double radius = 1.17;          // R_b [m]
  double density = 2700;         // rho_b
  double speed = 20;             // |v| at release [m/s]
  double incidence_deg = 0;      // angle of the velocity from the downward vertical, in x-z
  Vec3 spin = Vec3::Zero();      // initial spin [rad/s]
  double x = -1, y = -1;         // impact location; < 0: the centre of the box
};

// The analyses a scene asks for (scene analysis.*), each run only when given.
struct AnalysisSpec {
  std::optional<EnergyPropagationSpec> energy_propagation;  // MODEL.md 5.6
  std::optional<ForceChainSpec> force_chains;               // MODEL.md 5.7
  std::optional<FrameSpec> frames;                          // files for ParaView (frame_files.h)
};

struct ImpactSpec {
  Medium medium;
  DepositionOptions deposition;       // thickness H and how the sample is prepared
  Material contact = Material::impact();
  BoulderSpec boulder;
  double duration = 3.0;              // [s], at most
  double series_interval = 5e-4;      // [s]
  double time_step_factor = 0.2;      // f in dt = f t_crit
  double alpha_cri = 0.2;             // the scene's own bouncing criterion
  double alpha_max = 0.2;             // early stop: the verdict is final for alpha_cri up to this
  double window = 0.05;               // t_w [s]
  // "Model no more than the scene needs" (each reported when used):
  bool early_stop = true;             // stop once the verdict can no longer change
  bool auto_domain = false;           // cut the box to the wave criterion's extent (auto_domain.h)
  double domain_margin = 1.5;         // auto domain: factor on the wave-criterion extent
  double energy_tolerance = 0.05;     // energy drift / boulder's initial kinetic energy
  int threads = 0;
  // A fast body's Verlet margin in steps (Settings::skin_lifetime_steps, broad_phase.h); unset:
  // the engine's. A speed knob only: the results are the same bits whatever it is.
  std::optional<double> skin_lifetime_steps;
  AnalysisSpec analysis;              // none unless asked
  std::string output_dir;             // where a run writes files (frames); "": none can be written
};

struct Progress {
  double time, fraction, particle_steps_per_s, wall;
};

// Time series (common/series.h: the row both sides of the protocol agree on).
struct Series {
  std::vector<common::SeriesRow> rows;
};

// What the analyses asked for measured (the box's last run with the automatic domain).
struct AnalysisResult {
  std::optional<EnergyPropagation> energy_propagation;
  std::optional<ForceChains> force_chains;
  std::optional<FramesWritten> frames;
};

// One box the automatic domain ran (auto_domain.h), and why it grew past it or kept it.
struct DomainBox {
  double side = 0;                       // [m]
  std::size_t grains = 0;
  bool lateral_ok = false;               // MODEL.md 5.2's (L / H) t_a > T_imp
  double wave_arrival = -1, impact_duration = -1;  // t_a, T_imp [s]; common::kUndefined: not measured
  double energy_drift = 0;               // of the box's run, as ImpactMetrics
};

struct ImpactResult {
  ImpactMetrics metrics;
  Series series;
  AnalysisResult analysis;
  // What the run was.
  double dt = 0, time_step_factor = 0, simulated = 0;
  double wall = 0;                  // whole run, sample preparation included [s]
  double particle_steps_per_s = 0;  // impact phase only
  std::uint64_t steps = 0;
  std::uint64_t list_rebuilds = 0;  // neighbour list rebuilds of the impact (broad_phase.h)
  std::size_t grains = 0;
  double length = 0, width = 0;             // the box used (auto domain may cut it)
  bool early_stopped = false, auto_domain = false;
  int domain_attempts = 0;                  // auto domain: boxes tried (the last one is this run)
  std::vector<DomainBox> domain_boxes;      // auto domain: each box tried, in order
  StopRule stop_rule = StopRule::none;      // the early-stop rule that ended the run
  std::string early_stop_rule;              // its text (stop_rule.h rule_text), "" for none
  Sample sample_info;                       // porosity, H, ... (positions dropped)
  bool sample_reused = false;
};

ImpactResult run_impact(const ImpactSpec& spec, SampleStore& samples,
                        const std::function<void(const Progress&)>& progress = {},
                        const std::atomic<bool>* cancel = nullptr);

// MODEL.md 5.5: a grain of radius R_m dropped on a fixed boulder of radius R_b (no gravity in
// the contact, linear law): its contact time, measured and analytic pi sqrt(m / k_n).
struct CollisionResult {
  double measured = 0, analytic = 0, rebound_ratio = 0;
};
CollisionResult grain_on_boulder(const Medium& medium, const Material& contact, double boulder_radius);

// Thrown when a run is cancelled through its flag.
struct Cancelled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace talus
