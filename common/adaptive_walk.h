// When an adaptive case stops adding locations (SERVICE.md campaign `locations.adaptive`), the
// rule orchestrator/queue.cpp applies after each result, and how many locations the case runs
// by it: its locations taken one by one in a random order, without replacement, until its
// verdict is significant (verdict_confidence.h) or settled (bouncing.h), or every location is
// done. The daemon's ETA prices an adaptive case's queued locations by the walk.
#pragma once
#include <vector>

#include "bounce_prior.h"

namespace talus::common {

// Why a case with `bounced` of `done` locations bouncing and `to_come` more still to give
// (queued or running) of `locations` in all stops: significant when the verdict's exact
// interval, corrected for one look per done location, lies wholly on one side of p_cri
// (verdict_confidence); settled when whatever the locations to come give cannot change it
// (verdict_settled; none when nothing is to come); open otherwise.
enum class AdaptiveVerdict { open, significant, settled };
AdaptiveVerdict adaptive_verdict(int bounced, int done, int to_come, int locations, double p_cri);

// Where an adaptive case of `locations` stops: stop(done, bounced) for 0 <= bounced <= done <=
// locations, at p_cri and the verdicts' confidence (verdict_confidence.h).
class AdaptiveStop {
 public:
  AdaptiveStop(int locations, double p_cri);
  int locations() const { return n_; }
  bool stop(int done, int bounced) const { return stop_[std::size_t(done) * std::size_t(n_ + 1) + std::size_t(bounced)]; }

 private:
  int n_;
  std::vector<bool> stop_;
};

// The expected number of done locations when a case whose locations hold `bouncing` bouncing
// ones in all stops, from a state of `done` with `bounced` bouncing (done when already stopped).
double expected_locations(const AdaptiveStop& rule, int bouncing, int done, int bounced);

// The same when how many of its locations bounce is unknown: averaged over the count's posterior
// given `bounced` of `done`, from a Beta prior on the bounce probability (the bouncing count
// beta-binomial; Jeffreys's Beta(1/2, 1/2) by default, which weighs the cells that all bounce or
// none, as most of a diagram's are, more than a flat prior does; bounce_prior.h fits one to a
// store's cases).
double expected_locations(const AdaptiveStop& rule, int done, int bounced, const BetaPrior& prior = {});

}  // namespace talus::common
