// The early-stop rules of an impact run (early_stop.h).
#include "scenes/early_stop.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/metrics.h"

namespace talus {

// The settled rule's text spells out kSettledWindows (three): keep them in step.
const char* rule_text(StopRule rule) {
  switch (rule) {
    case StopRule::bounce_final:
      return "bounce final: bounce is final once t' exists and a whole window after it has "
             "F_i <= 0 (the boulder was clear of the medium for t_w: F^ <= 0 <= alpha_cri W for "
             "every alpha_cri >= 0)";
    case StopRule::settled:
      return "settled: the verdict is final for every alpha_cri <= alpha_max once the first "
             "rebound is over (V_boul <= 0 after t') and three whole windows in a row had "
             "|V_boul| < v_hop = (1 - alpha_max) g t_w / 2 and F_i > alpha_max W (a window with "
             "F_i <= alpha_max W needs |V_boul| >= v_hop at one of its ends)";
    case StopRule::none: return "";
  }
  return "";
}

double hop_speed(double alpha_max, double g, double window) {
  return std::max(0.0, (1 - alpha_max) * g * window / 2);
}

void hide_unknowable(StopRule rule, double t, ImpactMetrics& m) {
  std::ostringstream why;
  why << "the run stopped at t = " << t << " s once the ";
  if (rule == StopRule::bounce_final) {
    why << "bounce verdict was final, before the boulder came to rest";
    m.final_penetration.reset();
    m.undefined[common::kFinalPenetration] = why.str();
  } else if (rule == StopRule::settled) {
    why << "verdict was final (the settled rule), while the boulder may still creep into the layer";
    m.final_penetration.reset();
    m.undefined[common::kFinalPenetration] = why.str();
  }
}

EarlyStop::EarlyStop(const EarlyStopSetup& setup)
    : setup_(setup),
      hop_speed_(hop_speed(setup.alpha_max, setup.g, setup.window)),
      settled_load_(setup.alpha_max * setup.weight) {}

bool EarlyStop::observe(double t_prime, double t, double f_boul, double v_boul) {
  if (window_start_ < 0) window_start_ = t_prime;
  window_sum_ += f_boul;
  ++window_steps_;
  if (v_boul <= 0) rebound_over_ = true;
  if (!(std::abs(v_boul) < hop_speed_)) window_quiet_ = false;
  // The window closes with its last step: the next one, at t + dt, lies past its end.
  if (!past_window_end(t + setup_.dt, window_start_, setup_.window, setup_.dt)) return false;
  fired_ = close_window(window_sum_ / double(window_steps_));
  window_start_ += setup_.window;
  window_sum_ = 0;
  window_steps_ = 0;
  window_quiet_ = true;
  return fired_ != StopRule::none;
}

StopRule EarlyStop::close_window(double fi) {
  if (fi <= 0) return StopRule::bounce_final;  // clear of the medium for a whole window
  settled_windows_ = rebound_over_ && window_quiet_ && fi > settled_load_ ? settled_windows_ + 1 : 0;
  return settled_windows_ >= kSettledWindows ? StopRule::settled : StopRule::none;
}

}  // namespace talus
