// The cost model: what a campaign's jobs will cost before they run (POST /v1/campaigns?dry_run=true)
// and what its unfinished jobs still cost while it runs (a campaign's eta_seconds).
//
//   particle-steps = grains x steps                  (as the store counts them: run.grains x run.steps)
//   steps          = fraction x run.duration / dt    (fraction: of the duration actually simulated)
//   wall           = particle-steps / throughput + overhead   [s] of one worker slot
//   deposition     = its grains x seconds per grain  [s] of one slot, once per sample no done job
//                                                    of the store has run on
//
// Each factor is calibrated on the store's done jobs (Reads::done_runs) that say something about
// the job, else it takes its prior:
//   grains      the mean run.grains of done jobs on the same sample (its real count; with a domain
//               other than "fixed", of the same boulder radius too), else common::estimated_grains,
//               on the automatic domain times its first box's share of the sample's box
//               (common::first_box_side: a run that fails the lateral check grows its box)
//   dt          step_prior (MODEL.md 3 on the spec) times the mean ratio measured dt / step_prior
//               of done jobs with the same step law (grain radius law and density, stiffnesses,
//               f, boulder density), else times 1
//   fraction    run.simulated / run.duration (early stop ends runs early): the mean over the
//               case's done jobs, else the campaign's of the nearest boulder radius (R_b / R_m,
//               by ratio: a large boulder rebounds and settles late, a small one stops at once)
//               and of that radius the nearest thickness, else the store's jobs with early stop
//               of the same dimension and the nearest boulder radius, else kPriorFraction2d/3d;
//               always 1 when the spec turns early stop off
//   throughput  the engine's particle-steps per second of run.wall: over the case's done jobs
//               (a thick bed's rate is lower: 7.1e6 at H 50 R_m against 8.0e6 over the bundled
//               2D diagram, whose last jobs are its thickest), else the campaign's, else the
//               store's of the same dimension and the nearest time-step factor, else
//               kPriorThroughput2d/3d
//   overhead    the slot's time per job besides the engine's run: claim to result less run.wall
//               (protocol, sample load) plus the gap to the slot's next claim (dispatch; a gap of
//               kIdleGap or more is a slot that waited for work), over the campaign's done jobs
//               that reused their sample, else the store's, else kPriorOverhead
//   deposition  seconds per grain of a sample (common::estimated_grains of its whole box) of the
//               done jobs that deposited their sample (claim to result less run.wall less the
//               mean in-job overhead), by dimension, else kPriorDepositionPerGrain
// A calibration's job (calibration.h: a triaxial test, scene kind triaxial) has its own priors:
//   grains      the scene's triaxial.grains (exact: the test makes its sample of that many)
//   dt          triaxial_step_prior (MODEL.md 3 on its grains alone) times the mean measured ratio
//               of done triaxial tests with the same step law, else times 1
//   steps       (max_axial_strain / strain_rate) / dt for the shear, plus kPriorCompactionSteps
//   fraction    1 (basis spec: a test runs its whole shear)
// and the same throughput (a triaxial run counts its run.particle_steps).
// Proved by tests/daemon/test_cost_model.cpp (a held-out campaign, the prior, the critical step)
// and tests/daemon/test_calibration.cpp (the triaxial prior).
#pragma once
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "campaign.h"
#include "common/bounce_prior.h"
#include "reads.h"
#include "records.h"

namespace talus::orch {

// The prior throughput [particle-steps/s of the engine's run], by dimension: 3D, Talus on one
// thread on the 3D reference bed (README "Performance", deploy/bench/peers.sh: 3.76e6); 2D, the
// engine's own rate per slot on the bundled 2D diagram with 2 workers (eta_accuracy.py,
// 2026-12-20: 8.0e6-9.1e6 over nine runs; its beds are small: fewer cache misses).
inline constexpr double kPriorThroughput2d = 8.5e6;
inline constexpr double kPriorThroughput3d = 3.76e6;
// The prior slot time per job besides the engine's run [s]: what the model learns on the bundled
// 2D diagram with 2 workers (deploy/bench/eta_accuracy.py prints it: "overhead ... per job";
// 43-54 ms in the runs of README "Cost model").
inline constexpr double kPriorOverhead = 0.043;
// A slot idle this long [s] or longer between two done jobs waited for work (or the daemon was
// down): not a job's overhead.
inline constexpr double kIdleGap = 1.0;
// The prior deposition time of a sample [s per grain, one slot of one thread]: 2D, what the
// model learns from the bundled 2D diagram's nine beds (eta_accuracy.py prints it); 3D, the 20 m
// reference bed and the diagram's tallest (README "Performance": about 1e-2 and 1.25e-2 s of one
// core per grain).
inline constexpr double kPriorDepositionPerGrain2d = 2.5e-3;
inline constexpr double kPriorDepositionPerGrain3d = 1e-2;
// The prior fraction of run.duration a run with early stop simulates, by dimension: the mean of
// a bundled campaign's done runs (3 s each): 2D, the 2D diagram's 638 (0.31, 2026-12-20; 0.04 at
// R_b 1 R_m to 0.43 at 5 R_m); 3D, campaign-3d-probe.json's 12 (0.278; README "Automatic
// fidelity"). A run without early stop simulates all of it (basis spec).
inline constexpr double kPriorFraction2d = 0.31;
inline constexpr double kPriorFraction3d = 0.278;

// Where a factor of a prediction came from: the done jobs of the same case, of the same campaign,
// of the store; the spec itself (early stop off: the whole duration); the prior.
enum class Basis { case_jobs, campaign_jobs, store_jobs, spec, prior };
const char* basis_name(Basis b);  // "case", "campaign", "store", "spec", "prior"

// A calibrated value and where it came from.
struct Estimate {
  double value = 0;
  Basis basis = Basis::prior;
};

// What one job will cost.
struct JobCost {
  Estimate grains;            // bodies stepped besides the boulder
  Estimate dt;                // [s]
  Estimate fraction;          // of run.duration simulated
  Estimate throughput;        // [particle-steps/s of the engine's run]
  Estimate overhead;          // [s] of the slot besides the engine's run
  double steps = 0;           // fraction x duration / dt
  double particle_steps = 0;  // grains x steps
  double wall = 0;            // [s] on one worker slot: particle_steps / throughput + overhead
};

// The time step the engine will take (MODEL.md 3, README "Physics choices": dt = f t_crit, each
// body against its stiffest possible partner), from a spec or a scene (its medium, contact,
// boulder density and fidelity) and the boulder radius: the smallest grain the radius law
// allows, R_m (1 - s), and the boulder, each against the largest grain R_m (1 + s), the boulder
// and a wall (k_n = E_n r, no moments at walls); sqrt(m / k_n) and sqrt(I / k_b). The engine
// takes its sample's actual smallest grain, a little larger, hence the calibrated ratio.
double step_prior(const nlohmann::json& spec, double radius_rm);

// The steps a triaxial test's compaction takes (radius growth to sigma_3, the axes evened out,
// rest) before its shear, a prior: the mean of the reference calibration's three (75 561, 50 091
// and 33 394 steps at 100, 200 and 300 kPa on 10 000 grains, README "Calibration").
inline constexpr double kPriorCompactionSteps = 5.3e4;

// The time step of a triaxial scene (its medium, contact and fidelity): step_prior on its grains
// alone, no boulder (the largest grain stands in for it: it adds no smaller step).
double triaxial_step_prior(const nlohmann::json& scene);

// The store's last finished done jobs the cost model calibrates on besides the campaign's own:
// enough to cover several small campaigns' samples and laws, few enough that a poll of a large
// store stays cheap (the fields are read by SQLite, Reads::done_runs).
inline constexpr int kCalibrationJobs = 1000;

class CostModel {
 public:
  // Calibrated on these done jobs; none: the priors alone.
  explicit CostModel(const std::vector<DoneRun>& runs);

  // One job of case `c` of a campaign with normalized spec `normalized`; `campaign` is its id
  // ("" for a spec not stored).
  JobCost job(const nlohmann::json& normalized, const CaseSpec& c, const std::string& campaign) const;
  // The engine's rate on the campaign's done jobs, else on the store's of the spec's (or scene's)
  // dimension and nearest time-step factor, else the prior. The factor changes the rate: at
  // f 0.4 the engine ran 0.83 of its f 0.2 rate on the same 3D bed (README "Automatic fidelity").
  Estimate throughput(const std::string& campaign, const nlohmann::json& spec) const;
  // The rate of a case's own done jobs, else throughput(campaign, spec).
  Estimate case_throughput(const std::string& campaign, int case_index, const nlohmann::json& spec) const;
  Estimate overhead(const std::string& campaign) const;
  // [s] of one slot to deposit the sample of case `c` (its whole box), whether or not it is.
  Estimate deposition(const nlohmann::json& normalized, const CaseSpec& c) const;
  // Whether a done job of the store ran on this sample (its deposition is behind).
  bool deposited(const std::string& sample) const { return samples_.count(sample) > 0; }
  std::size_t done_jobs() const { return done_jobs_; }  // calibrated on
  // The prior of a case's bounce probability in a campaign of this dimension: fitted to the
  // store's impact cases of that dimension with a done job (their bouncing and done counts at
  // their campaigns' alpha_cri; common/bounce_prior.h), Jeffreys's with fewer than ten.
  common::BetaPrior bounce_prior(int dimension) const;

 private:
  struct Mean {
    double sum = 0, n = 0;
    void add(double x) { sum += x, n += 1; }
  };
  struct Work {
    double particle_steps = 0, seconds = 0;  // of the engine's runs (run.wall)
  };
  struct Slot {
    Mean overhead;              // of jobs that reused their sample: claim to result less run.wall, plus gap
    Mean in_job;                // the same without the gap
  };
  struct Depositions {
    double seconds = 0, grains = 0;  // claim to result less run.wall, and the samples' grains
    double jobs = 0;
  };
  Estimate fraction(const nlohmann::json& normalized, const CaseSpec& c, const std::string& campaign) const;
  JobCost triaxial_job(const nlohmann::json& scene, const std::string& campaign) const;
  void learn(const DoneRun& r);

  std::map<std::pair<std::string, int>, Mean> case_fraction_;  // (campaign, case)
  std::map<std::string, std::map<std::pair<double, double>, Mean>> campaign_fraction_;  // by (R_b, H) / R_m
  std::map<std::pair<int, double>, Mean> store_fraction_;  // early-stopped runs, by (dimension, R_b / R_m)
  std::map<std::string, Mean> grains_;   // by grains_key
  std::map<std::string, Mean> dt_ratio_; // measured dt / step_prior, by step-law key
  std::map<std::string, Work> campaign_work_;
  std::map<std::pair<std::string, int>, Work> case_work_;  // (campaign, case)
  std::map<std::pair<int, double>, Work> store_work_;  // by dimension and time-step factor
  std::map<std::string, Slot> campaign_slot_;
  Slot store_slot_;
  std::map<int, Depositions> depositions_;  // by dimension
  std::set<std::string> samples_;           // of done jobs
  struct Verdicts {
    int dimension = 3, bounced = 0, done = 0;
  };
  std::map<std::pair<std::string, int>, Verdicts> verdicts_;  // (campaign, case)
  mutable std::map<int, common::BetaPrior> bounce_priors_;  // by dimension, fitted once asked
  std::size_t done_jobs_ = 0;
};

// [s] until jobs of these walls are done on `workers` slots, taken in this order, each by the
// slot free first (list scheduling: about the work shared out evenly, and the tail where slots
// wait for the last ones).
double schedule_wall(const std::vector<double>& walls, int workers);

// What a whole plan will cost on `workers` slots of `threads` threads each.
struct CaseCost {
  CaseSpec spec;
  std::size_t jobs = 0;
  JobCost job;        // each of its jobs
  double wall = 0;    // [s] of the case alone on the workers (its jobs; not its sample's deposition)
};
// The samples a plan deposits first: those no done job of the store has run on.
struct DepositionCost {
  std::vector<std::pair<std::string, double>> samples;  // key, [s] of one slot
  double slot_seconds = 0;                               // their sum
};
// An adaptive campaign (locations.adaptive) at best: every case decided at the fewest locations
// that can make its verdict significant (common::fewest_decisive: all bouncing or none), the
// smaller of the two. The plan's totals are its worst: every location run.
struct AdaptiveBound {
  int fewest_bounce = 0, fewest_no_bounce = 0;  // locations per case
  struct Totals {
    double particle_steps = 0, slot_seconds = 0, core_hours = 0, wall = 0;
  };
  Totals lowest;  // every case decided at the fewer of its fewest locations
  // Every case at the locations it is expected to run before any result (common::
  // expected_locations from no location done: its prior; with locations.mean_tolerance at least
  // what its mean needs at the spread prior of its radius, mean_stop.h), as the ETA prices it at
  // the start: per case (the plan's order) and their mean.
  std::vector<double> case_expected;
  double expected_locations = 0;
  common::BetaPrior prior;  // of the bounce probability it was expected under (CostModel::bounce_prior)
  Totals expected;
};
struct PlanCost {
  std::vector<CaseCost> cases;
  std::size_t jobs = 0;
  double particle_steps = 0;
  DepositionCost depositions;
  double slot_seconds = 0;  // sum of the jobs' walls and the depositions'
  double core_hours = 0;    // slot_seconds x threads / 3600
  double wall = 0;          // [s] of the whole plan on the workers
  std::optional<AdaptiveBound> adaptive;  // adaptive campaigns only
};
PlanCost plan_cost(const CostModel& model, const Plan& plan, const std::string& campaign, int workers, int threads);

// [s] until a stored campaign's unfinished jobs are done on `workers` slots, priced at the spec
// its jobs run at (pilot.h jobs_spec: the pilot's choice, in mode auto): each queued job its
// predicted wall; each running one what remains of it given the time it has run since its claim
// (residual_time over its case's done jobs; with none, or while it deposits, its predicted wall
// less that time, at least 0), scheduled by schedule_wall; the first unfinished job (a running
// one first) on a sample no done job has run on also carries its deposition. `jobs` are the
// campaign's (Reads::jobs).
//
// An adaptive campaign (locations.adaptive; `jobs` read with their metrics) prices each case's
// queued jobs by adaptive_claims: as many as it is expected to claim still, not all of them.
double remaining_wall(const CostModel& model, const CampaignRow& c, const std::vector<CaseSpec>& cases,
                      const std::vector<JobRow>& jobs, int workers, double now);
// The same with the spec its jobs run at given (jobs_spec(c), when the caller has it already).
double remaining_wall(const CostModel& model, const CampaignRow& c, const nlohmann::json& spec,
                      const std::vector<CaseSpec>& cases, const std::vector<JobRow>& jobs, int workers, double now);

// Whether a campaign's ETA prices its cases' queued jobs by their expected locations: adaptive.
bool expected_locations_priced(const nlohmann::json& normalized);
// Per case with queued jobs of such a campaign: the queued jobs it is expected to claim still,
// common::expected_locations (the exact walk of its stop, its bouncing count's posterior from its
// done locations' verdicts at the campaign's alpha_cri, from `prior` (CostModel::bounce_prior); with
// locations.mean_tolerance at least what its mean needs at the spread of its done forces, mean_stop.h)
// less its done and running ones, at least 0. Empty for another campaign, or when a done job of
// `jobs` was read without its metrics.
std::map<int, double> adaptive_claims(const CampaignRow& c, const std::vector<CaseSpec>& cases,
                                      const std::vector<JobRow>& jobs, const common::BetaPrior& prior);

// [s] a job still has after running `ran`, if it takes one of `times` (the mean residual time:
// the mean of t - ran over the times t longer than ran); `predicted` - ran (at least 0) when
// none is longer. A job whose case varies (an early stop at some locations only) is not given
// 0 s left as soon as it passes the case's mean.
double residual_time(const std::vector<double>& times, double ran, double predicted);

}  // namespace talus::orch
