// How sure the global bouncing verdict of a case is (MODEL.md 5.3: the case bounces if n/N >=
// P_cri). The n bouncing locations of N done are read as a binomial sample of the case's bounce
// probability p; the verdict is `significant` when the exact (Clopper-Pearson) confidence
// interval of p lies wholly on one side of P_cri: low >= P_cri (bounces) or high < P_cri (does
// not). Such an interval always holds n/N, so a significant verdict is the verdict shown.
//
// Repeated looks. The diagram is polled while locations come in, and a caller may stop adding
// locations once a case is significant: the case is then judged once per done count, at most at
// every n from first_look to N_max (the locations planned), K = N_max - first_look + 1 looks.
// Each look uses the interval at one level L, the narrowest at which the chance that any of the
// looks shows a significant verdict on the wrong side of P_cri is at most alpha = 1 - confidence
// whatever p, computed exactly: the locations as a binomial walk at p = P_cri, where both of its
// one-sided errors peak (they rise as p nears P_cri from either side), each path counted at its
// first wrong look. Exact, it spends alpha where Bonferroni's 1 - alpha / K (the bracket the
// search starts from) leaves most of it: 49 looks at P_cri 0.6 err at most 0.0023 under
// Bonferroni, 0.048 at the exact level, so a case decides at fewer locations. Each (alpha_cri,
// P_cri) asked is its own question: sweeping the criteria is not corrected for.
#pragma once
#include <optional>

namespace talus::common {

// The family-wise confidence of a case's verdicts over all its looks (1 - alpha).
inline constexpr double kVerdictConfidence = 0.95;
// The done count from which a case is judged: its first location, as the diagram shows every
// case from its first result on.
inline constexpr int kFirstLook = 1;

struct ProportionInterval {
  double low = 0, high = 1;
};

// The exact two-sided interval of a binomial proportion from `successes` of `trials` at
// `confidence` (each tail (1 - confidence) / 2): [0, 1] for no trial. Throws
// std::invalid_argument unless 0 <= successes <= trials and 0 < confidence < 1.
ProportionInterval clopper_pearson(int successes, int trials, double confidence);

// The looks at a case of at most `max_trials` locations judged after each from `first_look` on:
// max(1, max_trials - first_look + 1).
int look_count(int max_trials, int first_look = kFirstLook);
// Bonferroni's level of one look of `looks` that keep `confidence` together: 1 - (1 - confidence)
// / looks (a bound: the exact level below is never above it).
double bonferroni_confidence(double confidence, int looks);
// The largest chance, over the bounce probability p, that a case judged at every done count from
// `first_look` to `max_trials` with intervals at `look_level` shows a significant verdict on the
// wrong side of p_cri at some look (the header's walk at p = p_cri).
double family_error(int max_trials, int first_look, double p_cri, double look_level);
// The exact level of each look: the narrowest whose family_error is at most 1 - confidence,
// between one look's 2 confidence - 1 and Bonferroni's (bisection; cached per argument set).
double look_confidence(int max_trials, int first_look, double p_cri, double confidence);

struct VerdictConfidence {
  double level = kVerdictConfidence;       // family-wise, over all looks
  int looks = 1;                           // K
  double look_level = kVerdictConfidence;  // the level of `interval`: look_confidence over the K looks
  ProportionInterval interval;             // of the bounce probability, at look_level
  std::optional<bool> significant;         // empty when no location is done; false before first_look
};

// The confidence of the verdict of `bounced` of `done` locations, for a case of `locations`
// planned (the most looks it can have).
VerdictConfidence verdict_confidence(int bounced, int done, int locations, double p_cri,
                                     double confidence = kVerdictConfidence, int first_look = kFirstLook);

// The fewest done locations at which a case of `locations` planned can be significant: all of
// them bouncing (`bounce`) or none; `locations` when no count short of it can be (then an
// adaptive case runs every location). What an adaptive campaign costs at best.
int fewest_decisive(int locations, double p_cri, bool bounce, double confidence = kVerdictConfidence,
                    int first_look = kFirstLook);

}  // namespace talus::common
