// The early-stop rules of an impact run (README "Early stop"): stop once the MODEL.md 5.3
// verdict can no longer change, for any alpha_cri >= 0. Watched window by window from t', over
// the same windows as the verdict's (impact_metrics.h, past_window_end):
//  - bounce is final once a whole window after t' has F_i <= 0: the boulder was clear of the
//    medium for t_w, and F^ <= 0 <= alpha_cri W whatever alpha_cri;
//  - no-bounce is final once the boulder has rested kRestWindows whole windows in a row, each
//    with F_i > kRestLoad W: a resting boulder carried by the medium is not going to leave.
// A run reports the rule that fired (rule_text) and, for the bounce rule, leaves undefined what
// it cannot know: the final penetration of a boulder still in the air (hide_unknowable).
#pragma once
#include <cstdint>

#include "scenes/impact_metrics.h"
#include "scenes/stop_rule.h"

namespace talus {

// At rest: |V_boul| below this fraction of |V_0| (far below any rebound speed, yet above the
// jiggle of a boulder settled on vibrating grains) ...
inline constexpr double kRestSpeed = 1e-3;
// ... and kinetic energy below this fraction of its initial value (V_boul is vertical only:
// the energy also catches sliding and spin; 1e-6 = kRestSpeed squared).
inline constexpr double kRestEnergy = 1e-6;
// Whole windows of rest in a row before no-bounce is final: a single quiet window could still
// be a boulder pausing at the top of a slow rebound.
inline constexpr int kRestWindows = 2;
// A rest window's F_i must exceed this fraction of W: a boulder carried by the medium has
// F_i ~ W, one that spent much of the window off the medium has less.
inline constexpr double kRestLoad = 0.5;

// The metrics a run stopped by `rule` at time t cannot know, made undefined with the reason
// (common/metrics.h): after bounce_final the boulder is still in flight, so its final
// penetration is not known. Nothing for none and rest (the boulder is at rest).
void hide_unknowable(StopRule rule, double t, ImpactMetrics& metrics);

// What the rules are told about the run.
struct EarlyStopSetup {
  double window = 0;     // t_w [s]
  double dt = 0;         // time step [s]
  double v0 = 0;         // |V_0| [m/s]
  double ekb0 = 0;       // initial kinetic energy of the boulder [J]
  double weight = 0;     // W = M_b g [N]
};

class EarlyStop {
 public:
  explicit EarlyStop(const EarlyStopSetup& setup);
  // Called after every step from t' on (t' included) with the step's time, F_boul and V_boul,
  // and the boulder's kinetic energy; true once the verdict is final.
  bool observe(double t_prime, double t, double f_boul, double v_boul, double ek);
  // The rule that made observe() return true; none before.
  StopRule fired() const { return fired_; }

 private:
  StopRule close_window(double fi);

  EarlyStopSetup setup_;
  double rest_speed_, rest_energy_, rest_load_;  // the thresholds in the run's units
  double window_start_ = -1, window_sum_ = 0;
  std::uint64_t window_steps_ = 0;
  bool window_at_rest_ = true;  // every step of the open window so far at rest
  int rest_windows_ = 0;        // whole rest windows in a row, each carried by the medium
  StopRule fired_ = StopRule::none;
};

}  // namespace talus
