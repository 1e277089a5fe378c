// The derived metrics of an impact run (MODEL.md 5.2) and its bouncing inputs (5.3), as a pure
// function of what the run recorded (series_recorder.h) and a few facts of the scene: testable
// on a hand-made series.
//
//  max F_boul, its time    the largest series row of F_boul (interval means)
//  T_imp                   from t_first to the first row after the peak with F_boul <= 0
//  penetration             max Z_boul of the first impact (up to the end of the first rebound,
//                          below: a boulder that bounces may land again, deeper, much later)
//                          and the final Z_boul, at the run's last step
//  rebound velocity        max V_boul over the steps after t_first, up to the end of the first
//                          rebound: the first step after t' with V_boul <= 0 (its apex, or the
//                          boulder falling back into its crater) or the end of the first window
//                          after t' with F_i <= 0 (clear of the medium), whichever comes first;
//                          the end of the run without either
//  max dF_bott, amplif.    largest row of F_bott - F_bott(0); its ratio to max F_boul
//  t_a, wave speed         first row with dF_bott above kWaveArrivalFraction of its max, less
//                          t_first; H / t_a
//  lateral check           (L / H) t_a > T_imp: the wave reflected by a side wall comes back
//                          after the impact (L: the box side, the smaller one in 3D); when it
//                          fails, the validity flag lateral_walls with the numbers
//                          (common/validity.h)
//  impulse error           |sum_rows (F_boul - W) n_row dt - M_b (V_end - V_0)| / (M_b |V_0|)
//  window averages F_i     F_boul over whole windows t_w from t' (window_averages)
//  restitution             at the step of largest V_boul from t' to that same end: -V_z / V_0z,
//                          V_x / V_0x, |V| / |V_0|, E_kb / E_kb0
//  Why the first rebound ends there: a grain thrown up by the impact may strike the boulder in
//  flight long after it left the layer (seen on a 2D bed: 0.35 s later, V_boul 6.36 -> 6.75
//  m/s); that is not the layer's rebound, and a run stopped early at the clear window (the
//  bounce-final rule, early_stop.h) reports the same first rebound as the full run. A boulder
//  that does not leave the layer rebounds once and falls back (V_boul <= 0): later jiggles in
//  its crater are not a rebound either, and the settled rule stops after that fall.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/validity.h"
#include "scenes/series_recorder.h"
#include "vec.h"

namespace talus {

struct ImpactMetrics {
  double max_f_boul = 0, t_max_f_boul = 0;  // [N], [s]
  double t_first_contact = -1, impact_duration = -1;  // T_imp; -1 when undefined
  double rebound_velocity = 0;              // max V_boul of the first rebound [m/s]
  double max_penetration = 0;                     // max Z_boul of the first impact [m]
  std::optional<double> final_penetration = 0.0;  // empty when the run could not know it
  // Metrics the run could not know (common/metrics.h), by name, with the reason.
  std::map<std::string, std::string> undefined;
  double max_df_bott = 0, amplification = 0;
  double wave_arrival = -1, wave_speed = -1;
  bool lateral_ok = false;                  // (L / H) t_a > T_imp
  std::vector<common::ValidityFlag> validity;  // the model's limits the run broke (lateral_walls)
  double energy_drift = 0;                  // max |E_t - E_t0| / E_kb0 over the run
  double impulse_error = 0;                 // |int (F_boul - W) dt - M_b dV| / (M_b |V_0|)
  // Bouncing inputs (MODEL.md 5.3): t' and the window averages F_i of the scene's window.
  double t_prime = -1;                      // first time V_boul > 0; -1 if never
  std::vector<double> window_forces;        // F_i [N]
  double weight = 0;                        // W = M_b g [N]
  bool bounced = false;                     // verdict for the scene's own alpha_cri
  // Restitution of the first rebound: normal, tangential, velocity and energy ratios.
  double r_n = 0, r_t = 0, r_v = 0, r_e = 0;
};

// The wave has arrived at the bottom when dF_bott first exceeds this fraction of its maximum:
// above the noise of a bed at rest, early on the rising front.
inline constexpr double kWaveArrivalFraction = 0.01;

// The facts of the scene the metrics need besides the recording.
struct ImpactFacts {
  double mass = 0;          // M_b [kg]
  double weight = 0;        // W = M_b g [N]
  Vec3 v0 = Vec3::Zero();   // release velocity [m/s]
  double ekb0 = 0;          // initial kinetic energy of the boulder [J]
  double height = 0;        // H, the layer's measured thickness [m]
  double lateral = 0;       // L, the box side (2D: the length; 3D: the smaller side) [m]
  double window = 0;        // t_w [s]
  double alpha_cri = 0;     // the scene's own bouncing criterion
};

ImpactMetrics impact_metrics(const Recording& recording, const ImpactFacts& facts);

// Windows [start, start + t_w) of steps of length dt: a step at time t lies past the window's
// end when t >= start + t_w - dt / 2 (half a step of slack against rounding in t).
inline bool past_window_end(double t, double start, double tw, double dt) {
  return t >= start + tw - 0.5 * dt;
}

// Window averages of F_boul from t' on: whole windows only (the last one counts when it is
// short of whole by at most one step; a partial one when none is whole); none without t'.
std::vector<double> window_averages(const std::vector<BoulderReading>& steps, double t_prime,
                                    double tw, double dt);

// The end of the first rebound: the first step after t' with V_boul <= 0, or the last step of
// the first of those windows with F_i <= 0 when that comes first; +infinity when neither
// happened (no t', or a boulder still rising at the end of the run).
double first_rebound_end(const std::vector<BoulderReading>& steps, double t_prime, double tw, double dt);

}  // namespace talus
