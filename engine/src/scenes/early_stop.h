// The early-stop rules of an impact run (README "Early stop"): stop once the MODEL.md 5.3
// verdict can no longer change for any alpha_cri in [0, alpha_max] (criteria.alpha_max, the
// largest of interest). Watched window by window from t', over the same windows as the
// verdict's (impact_metrics.h, past_window_end):
//  - bounce is final once a whole window after t' has F_i <= 0: the boulder was clear of the
//    medium for t_w, and F^ <= 0 <= alpha_cri W whatever alpha_cri;
//  - the verdict is final once the boulder has settled: the first rebound is over (V_boul back
//    to <= 0 after t') and kSettledWindows whole windows in a row had |V_boul| < v_hop at every
//    step and F_i > alpha_max W. The bound: M dV/dt = F_boul - W, so a window averages
//    F_i <= alpha W only if V_boul falls by (1 - alpha) g t_w across it, and then |V_boul| is at
//    least v_hop = (1 - alpha_max) g t_w / 2 at one of its ends. A settled boulder has no such
//    speed; that the medium will not give it one again is the rule's assumption, checked on
//    finished runs (README "Early stop": the layer still rebounding just after t', a grain
//    falling on the boulder long after).
// A run reports the rule that fired (rule_text) and leaves undefined what it cannot know
// (hide_unknowable): after the bounce rule the boulder is in flight, after the settled rule it
// may still creep into the layer.
#pragma once
#include <cstdint>

#include "scenes/impact_metrics.h"
#include "scenes/stop_rule.h"

namespace talus {

// Whole settled windows in a row before the verdict is final: one or two quiet windows just
// after t' can be a boulder riding a layer that still rebounds (two let 3 of 624 runs of the 2D
// diagram change verdict, README "Early stop").
inline constexpr int kSettledWindows = 3;

// v_hop = (1 - alpha_max) g t_w / 2 [m/s]: the least |V_boul| at one end of a window whose F_i
// is at most alpha_max W (0 once alpha_max >= 1: the settled rule then never fires).
double hop_speed(double alpha_max, double g, double window);

// The metrics a run stopped by `rule` at time t cannot know, made undefined with the reason
// (common/metrics.h): the final penetration, after bounce_final (the boulder in flight) and
// after settled (the boulder may still creep). Nothing for none. The other metrics are those
// of the first impact and rebound, over by then (impact_metrics.h).
void hide_unknowable(StopRule rule, double t, ImpactMetrics& metrics);

// What the rules are told about the run.
struct EarlyStopSetup {
  double window = 0;     // t_w [s]
  double dt = 0;         // time step [s]
  double weight = 0;     // W = M_b g [N]
  double alpha_max = 0;  // the largest alpha_cri of interest
  double g = 0;          // |gravity| [m/s^2]
};

class EarlyStop {
 public:
  explicit EarlyStop(const EarlyStopSetup& setup);
  // Called after every step from t' on (t' included) with the step's time, F_boul and V_boul;
  // true once the verdict is final.
  bool observe(double t_prime, double t, double f_boul, double v_boul);
  // The rule that made observe() return true; none before.
  StopRule fired() const { return fired_; }

 private:
  StopRule close_window(double fi);

  EarlyStopSetup setup_;
  double hop_speed_, settled_load_;  // v_hop and alpha_max W
  double window_start_ = -1, window_sum_ = 0;
  std::uint64_t window_steps_ = 0;
  bool rebound_over_ = false;   // V_boul has been <= 0 since t'
  bool window_quiet_ = true;    // every step of the open window so far below v_hop
  int settled_windows_ = 0;     // whole settled windows in a row
  StopRule fired_ = StopRule::none;
};

}  // namespace talus
