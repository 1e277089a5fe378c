// Which early-stop rule ended an impact run (README "Early stop"; the rules: early_stop.h), as
// ImpactResult reports it. Its own header so that a result can name the rule without the
// rules' machinery.
#pragma once

namespace talus {

enum class StopRule {
  none,          // not stopped early (the duration ended it, or early stop is off)
  bounce_final,  // a whole window after t' with F_i <= 0
  settled,       // kSettledWindows windows below the hop speed after the first rebound
};

// The rule in words, as a run reports it (run.early_stop_rule; early_stop.h's numbers spelled
// out), starting with its name ("bounce final: ...", "settled: ..."); "" for none. In
// early_stop.cpp, next to the numbers.
const char* rule_text(StopRule rule);

}  // namespace talus
