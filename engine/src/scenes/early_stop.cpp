// The early-stop rules of an impact run (early_stop.h).
#include "scenes/early_stop.h"

#include <cmath>
#include <sstream>

#include "common/metrics.h"

namespace talus {

// The rest rule spells out kRestSpeed, kRestEnergy, kRestWindows and kRestLoad: keep them in step.
const char* rule_text(StopRule rule) {
  switch (rule) {
    case StopRule::bounce_final:
      return "bounce final: bounce is final once t' exists and a whole window after it has "
             "F_i <= 0 (the boulder was clear of the medium for t_w: F^ <= 0 <= alpha_cri W for "
             "every alpha_cri >= 0)";
    case StopRule::rest:
      return "rest: no-bounce is final once the boulder has rested for two whole windows "
             "(|V_boul| < 1e-3 |V_0|, kinetic energy < 1e-6 of its initial value) with both "
             "windows' F_i > 0.5 W";
    case StopRule::none: return "";
  }
  return "";
}

void hide_unknowable(StopRule rule, double t, ImpactMetrics& m) {
  if (rule != StopRule::bounce_final) return;
  std::ostringstream why;
  why << "the run stopped at t = " << t
      << " s once the bounce verdict was final, before the boulder came to rest";
  m.final_penetration.reset();
  m.undefined[common::kFinalPenetration] = why.str();
}

EarlyStop::EarlyStop(const EarlyStopSetup& setup)
    : setup_(setup),
      rest_speed_(kRestSpeed * setup.v0),
      rest_energy_(kRestEnergy * setup.ekb0),
      rest_load_(kRestLoad * setup.weight) {}

bool EarlyStop::observe(double t_prime, double t, double f_boul, double v_boul, double ek) {
  if (window_start_ < 0) window_start_ = t_prime;
  window_sum_ += f_boul;
  ++window_steps_;
  if (!(std::abs(v_boul) < rest_speed_ && ek < rest_energy_)) window_at_rest_ = false;
  // The window closes with its last step: the next one, at t + dt, lies past its end.
  if (!past_window_end(t + setup_.dt, window_start_, setup_.window, setup_.dt)) return false;
  fired_ = close_window(window_sum_ / double(window_steps_));
  window_start_ += setup_.window;
  window_sum_ = 0;
  window_steps_ = 0;
  window_at_rest_ = true;
  return fired_ != StopRule::none;
}

StopRule EarlyStop::close_window(double fi) {
  if (fi <= 0) return StopRule::bounce_final;  // clear of the medium for a whole window
  rest_windows_ = window_at_rest_ && fi > rest_load_ ? rest_windows_ + 1 : 0;
  return rest_windows_ >= kRestWindows ? StopRule::rest : StopRule::none;
}

}  // namespace talus
