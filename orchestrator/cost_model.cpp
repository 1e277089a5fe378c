// The cost model (cost_model.h): calibration on done jobs, a job's prediction, a plan's total and
// a campaign's remaining wall.
#include "cost_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <numbers>
#include <queue>

#include "calibration.h"
#include "mean_stop.h"
#include "pilot.h"
#include "stats.h"
#include "common/adaptive_walk.h"
#include "common/bouncing.h"
#include "common/domain_guess.h"
#include "common/grain_count.h"
#include "common/triaxial.h"
#include "common/verdict_confidence.h"

namespace talus::orch {

using nlohmann::json;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

bool positive(double x) { return std::isfinite(x) && x > 0; }

// The number at `path` ("/medium/density") of a spec, a scene or a run; NaN when absent or not a
// number (a stored scene of another version may lack a field: that run then says nothing of it).
double number(const json& j, const char* path) {
  const json::json_pointer p(path);
  if (!j.is_object() || !j.contains(p)) return kNaN;
  const json& v = j.at(p);
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;  // SQLite's json_extract gives 1 / 0
  return v.is_number() ? v.get<double>() : kNaN;
}

bool early_stop(const json& spec) { return number(spec, "/fidelity/early_stop") != 0; }  // NaN: the default, on

double mean(const double sum, const double n) { return n > 0 ? sum / n : kNaN; }

// A number as part of a key, to 12 digits: SQLite hands stored reals back to 15 (json_object's
// "%!.15g"), and the defaults of a spec carry 17 (1/3).
std::string key_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  return text;
}

// What the time step depends on besides the boulder radius (MODEL.md 3): the grain radius law
// and density, the stiffnesses, the safety factor, the boulder's density. Not H, L or the seed.
std::string step_law_key(const json& s) {
  std::string key;
  for (const char* path : {"/medium/mean_radius", "/medium/radius_spread", "/medium/density", "/contact/normal_modulus",
                           "/contact/stiffness_ratio", "/contact/rolling_stiffness", "/fidelity/time_step_factor",
                           "/boulder/density"})
    key += key_number(number(s, path)) + " ";
  return key;
}

// A spec's or a scene's fidelity.domain: "fixed" (the default), "auto", or a box side [m].
json domain_of(const json& s) {
  const json::json_pointer p("/fidelity/domain");
  return s.is_object() && s.contains(p) ? s.at(p) : json("fixed");
}

// Whose grain count a run tells: its sample's with the whole box ("fixed"), else the sample's
// cropped around a boulder of that radius.
std::string grains_key(const json& s, const std::string& sample, double radius_rm) {
  const json domain = domain_of(s);
  std::string key = sample + "|" + (domain.is_number() ? key_number(domain.get<double>()) : domain.dump());
  if (domain != "fixed") key += "|" + key_number(radius_rm);
  return key;
}

// (The cost model's scene subset has every field, null where a scene has none: Reads::done_runs.)
bool is_triaxial(const json& scene) { return scene.is_object() && scene.contains("kind") && scene["kind"] == common::triaxial::kKind; }

// A triaxial scene as step_prior reads it: the largest grain, of the grains' density, as the
// boulder.
json triaxial_step_law(const json& scene) {
  json s = scene;
  s["boulder"] = {{"density", number(scene, "/medium/density")}};
  return s;
}

// The dt ratio's key of a triaxial scene: apart from the impacts' (radii grow in its compaction).
std::string triaxial_law_key(const json& scene) { return "triaxial " + step_law_key(triaxial_step_law(scene)); }

// k_n of a pair of spheres of radii a and b of one medium (MODEL.md 2: 2 E_n a b / (a + b)).
double pair_kn(double en, double a, double b) { return 2 * en * a * b / (a + b); }

// The dimension of a spec or a scene (the schema's default: 3).
int dimension_of(const json& s) { return number(s, "/dimension") == 2 ? 2 : 3; }

// The key of the store's engine rates: dimension and time-step factor (0 when unsaid).
std::pair<int, double> rate_key(const json& s) {
  const double f = number(s, "/fidelity/time_step_factor");
  return {dimension_of(s), std::isfinite(f) ? f : 0.0};
}

// common::estimated_grains of the whole bed of a spec's or a scene's medium at this thickness.
double bed_grains(const json& s, double thickness_rm) {
  const double rm = number(s, "/medium/mean_radius");
  return common::estimated_grains(dimension_of(s), number(s, "/medium/length"), number(s, "/medium/width"),
                                  thickness_rm * rm, rm, number(s, "/medium/radius_spread"));
}

// The share of a sample's grains that a run on the automatic domain steps before it has run:
// its first box (common::first_box_side) over the sample's box, less the grains the cut drops;
// 1 when the box is the whole sample (the engine then runs the fixed box). The box is centred on
// the location; priced at the sample's centre, where a box fits widest. NaN when the spec lacks a
// field.
double auto_domain_share(const json& s, double radius_rm) {
  const double rm = number(s, "/medium/mean_radius"), en = number(s, "/contact/normal_modulus");
  const double length = number(s, "/medium/length"), width = number(s, "/medium/width");
  const double rb = radius_rm * rm;
  common::BoxGuess g;
  g.normal_modulus = en;
  g.grain_density = number(s, "/medium/density");
  g.mean_radius = rm;
  g.boulder_radius = rb;
  g.boulder_density = number(s, "/boulder/density");
  g.kn = pair_kn(en, rm, rb);
  g.margin = number(s, "/fidelity/domain_margin");
  // The box: the first free side and the fixed bands along its walls (common/domain_guess.h).
  const double rmax = rm * (1 + number(s, "/medium/radius_spread"));
  const double L = common::first_box_side(g) + 2 * common::kFixedBandRadii * rmax;
  if (!std::isfinite(L)) return kNaN;
  // The crop keeps the grains wholly inside the box (engine/src/scenes/auto_domain.h): their
  // centres at least a radius, R_m on average, from its sides. The fixed ones are stepped too.
  const double inside = std::max(0.0, L - 2 * rm);
  if (dimension_of(s) == 2) return L >= length ? 1.0 : inside / length;
  return L >= std::min(length, width) ? 1.0 : inside * inside / (length * width);
}

}  // namespace

const char* basis_name(Basis b) {
  switch (b) {
    case Basis::case_jobs: return "case";
    case Basis::campaign_jobs: return "campaign";
    case Basis::store_jobs: return "store";
    case Basis::spec: return "spec";
    case Basis::prior: return "prior";
  }
  return "prior";
}

double step_prior(const json& s, double radius_rm) {
  const double rm = number(s, "/medium/mean_radius"), spread = number(s, "/medium/radius_spread");
  const double grain_density = number(s, "/medium/density"), boulder_density = number(s, "/boulder/density");
  const double en = number(s, "/contact/normal_modulus"), alpha = number(s, "/contact/stiffness_ratio");
  const double beta = number(s, "/contact/rolling_stiffness"), f = number(s, "/fidelity/time_step_factor");
  for (double x : {rm, grain_density, boulder_density, en, f, radius_rm})
    if (!positive(x)) return kNaN;
  if (!(spread >= 0 && spread < 1) || !(alpha >= 0) || !(beta >= 0)) return kNaN;
  const double smallest = rm * (1 - spread), largest = rm * (1 + spread), boulder = radius_rm * rm;
  double t = std::numeric_limits<double>::infinity();
  // A sphere (radius a, density rho) against a partner sphere of radius b (MODEL.md 2: k_n =
  // 2 E_n a b / (a + b), k_b = beta alpha k_n a b) and against a wall (k_n = E_n a).
  auto body = [&](double a, double rho) {
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * a * a * a, inertia = 0.4 * m * a * a;
    for (double b : {largest, boulder}) {
      const double kn = pair_kn(en, a, b), kb = beta * alpha * kn * a * b;
      t = std::min(t, std::sqrt(m / kn));
      if (kb > 0) t = std::min(t, std::sqrt(inertia / kb));
    }
    t = std::min(t, std::sqrt(m / (en * a)));
  };
  body(smallest, grain_density);
  body(boulder, boulder_density);
  return f * t;
}

double triaxial_step_prior(const json& scene) {
  return step_prior(triaxial_step_law(scene), 1 + number(scene, "/medium/radius_spread"));
}

CostModel::CostModel(const std::vector<DoneRun>& runs) {
  for (const DoneRun& r : runs) learn(r);
}

void CostModel::learn(const DoneRun& r) {
  ++done_jobs_;
  if (!r.sample.empty()) samples_.insert(r.sample);
  if (r.bounced) {
    Verdicts& v = verdicts_[{r.campaign, r.case_index}];
    v.dimension = dimension_of(r.scene);
    v.bounced += *r.bounced;
    ++v.done;
  }
  const double grains = number(r.run, "/grains"), steps = number(r.run, "/steps");
  // An impact's run says its grains, a triaxial test's its particle-steps (common/triaxial.h).
  const double work = positive(grains) && positive(steps) ? grains * steps : number(r.run, "/particle_steps");
  const double wall = number(r.run, "/wall");
  if (positive(work) && positive(wall)) {
    for (Work* w : {&case_work_[{r.campaign, r.case_index}], &campaign_work_[r.campaign],
                    &store_work_[rate_key(r.scene)]}) {
      w->particle_steps += work;
      w->seconds += wall;
    }
  }
  // The slot's time besides the run: a job that deposited its sample (run.sample.reused false)
  // tells the deposition, the others the overhead.
  if (std::isfinite(wall) && r.occupancy >= wall) {
    const double in_job = r.occupancy - wall;
    if (number(r.run, "/sample/reused") == 0) {
      const double sample_grains = bed_grains(r.scene, number(r.scene, "/medium/thickness_rm"));
      if (positive(sample_grains)) {
        Depositions& d = depositions_[dimension_of(r.scene)];
        d.seconds += in_job;
        d.grains += sample_grains;
        d.jobs += 1;
      }
    } else {
      const double gap = std::isfinite(r.gap) && r.gap >= 0 && r.gap < kIdleGap ? r.gap : 0.0;
      for (Slot* s : {&campaign_slot_[r.campaign], &store_slot_}) {
        s->in_job.add(in_job);
        s->overhead.add(in_job + gap);
      }
    }
  }
  if (is_triaxial(r.scene)) {
    const double dt = number(r.run, "/dt"), prior = triaxial_step_prior(r.scene);
    if (positive(dt) && positive(prior)) dt_ratio_[triaxial_law_key(r.scene)].add(dt / prior);
    return;
  }
  const double radius_rm = number(r.scene, "/boulder/radius_rm");
  if (positive(grains)) grains_[grains_key(r.scene, r.sample, radius_rm)].add(grains);
  const double dt = number(r.run, "/dt"), prior = step_prior(r.scene, radius_rm);
  if (positive(dt) && positive(prior)) dt_ratio_[step_law_key(r.scene)].add(dt / prior);
  const double duration = number(r.scene, "/run/duration"), simulated = number(r.run, "/simulated");
  if (positive(duration) && simulated >= 0) {
    const double f = std::min(1.0, simulated / duration);
    case_fraction_[{r.campaign, r.case_index}].add(f);
    campaign_fraction_[r.campaign][{radius_rm, number(r.scene, "/medium/thickness_rm")}].add(f);
    if (early_stop(r.scene) && positive(radius_rm)) store_fraction_[{dimension_of(r.scene), radius_rm}].add(f);
  }
}

common::BetaPrior CostModel::bounce_prior(int dimension) const {
  const auto known = bounce_priors_.find(dimension);
  if (known != bounce_priors_.end()) return known->second;
  std::vector<std::pair<int, int>> cases;
  for (const auto& [key, v] : verdicts_)
    if (v.dimension == dimension) cases.emplace_back(v.bounced, v.done);
  return bounce_priors_[dimension] = common::fit_bounce_prior(cases);
}

Estimate CostModel::throughput(const std::string& campaign, const json& spec) const {
  const auto c = campaign_work_.find(campaign);
  if (!campaign.empty() && c != campaign_work_.end() && c->second.seconds > 0)
    return {c->second.particle_steps / c->second.seconds, Basis::campaign_jobs};
  const auto [dimension, f] = rate_key(spec);
  const Work* nearest = nullptr;
  double distance = kInf;
  for (const auto& [key, w] : store_work_)
    if (key.first == dimension && w.seconds > 0 && std::abs(key.second - f) < distance)
      nearest = &w, distance = std::abs(key.second - f);
  if (nearest) return {nearest->particle_steps / nearest->seconds, Basis::store_jobs};
  return {dimension == 2 ? kPriorThroughput2d : kPriorThroughput3d, Basis::prior};
}

Estimate CostModel::case_throughput(const std::string& campaign, int case_index, const json& spec) const {
  const auto c = case_work_.find({campaign, case_index});
  if (!campaign.empty() && c != case_work_.end() && c->second.seconds > 0)
    return {c->second.particle_steps / c->second.seconds, Basis::case_jobs};
  return throughput(campaign, spec);
}

Estimate CostModel::overhead(const std::string& campaign) const {
  const auto c = campaign_slot_.find(campaign);
  if (!campaign.empty() && c != campaign_slot_.end() && c->second.overhead.n > 0)
    return {mean(c->second.overhead.sum, c->second.overhead.n), Basis::campaign_jobs};
  if (store_slot_.overhead.n > 0) return {mean(store_slot_.overhead.sum, store_slot_.overhead.n), Basis::store_jobs};
  return {kPriorOverhead, Basis::prior};
}

Estimate CostModel::deposition(const json& n, const CaseSpec& c) const {
  const int dimension = dimension_of(n);
  const double grains = bed_grains(n, c.thickness_rm);
  const auto d = depositions_.find(dimension);
  if (d != depositions_.end() && d->second.grains > 0) {
    // Less the in-job overhead a job that reused its sample shows (load, protocol).
    const double in_job = store_slot_.in_job.n > 0 ? mean(store_slot_.in_job.sum, store_slot_.in_job.n) : 0.0;
    const double per_grain = std::max(0.0, d->second.seconds - d->second.jobs * in_job) / d->second.grains;
    return {grains * per_grain, Basis::store_jobs};
  }
  return {grains * (dimension == 2 ? kPriorDepositionPerGrain2d : kPriorDepositionPerGrain3d), Basis::prior};
}

Estimate CostModel::fraction(const json& normalized, const CaseSpec& cs, const std::string& campaign) const {
  if (!early_stop(normalized)) return {1.0, Basis::spec};
  if (!campaign.empty()) {
    const auto c = case_fraction_.find({campaign, cs.index});
    if (c != case_fraction_.end()) return {mean(c->second.sum, c->second.n), Basis::case_jobs};
    // The campaign's runs of the nearest boulder radius, then of the nearest thickness (by
    // ratio; ties: the smaller).
    const auto k = campaign_fraction_.find(campaign);
    if (k != campaign_fraction_.end() && !k->second.empty()) {
      auto away = [](double a, double b) { return std::isfinite(a) && a > 0 ? std::abs(std::log(a / b)) : kInf; };
      const Mean* best = nullptr;
      std::pair<double, double> best_distance{kInf, kInf};
      for (const auto& [key, m] : k->second) {
        const std::pair<double, double> d{away(key.first, cs.radius_rm), away(key.second, cs.thickness_rm)};
        if (!best || d < best_distance) best = &m, best_distance = d;
      }
      return {mean(best->sum, best->n), Basis::campaign_jobs};
    }
  }
  // The store's runs of the nearest boulder radius by ratio (ties: the smaller radius).
  const Mean* nearest = nullptr;
  double distance = std::numeric_limits<double>::infinity();
  const int dimension = dimension_of(normalized);
  for (const auto& [key, m] : store_fraction_) {
    if (key.first != dimension) continue;
    const double d = std::abs(std::log(key.second / cs.radius_rm));
    if (d < distance) {
      distance = d;
      nearest = &m;
    }
  }
  if (nearest) return {mean(nearest->sum, nearest->n), Basis::store_jobs};
  return {dimension == 2 ? kPriorFraction2d : kPriorFraction3d, Basis::prior};
}

JobCost CostModel::triaxial_job(const json& scene, const std::string& campaign) const {
  JobCost j;
  j.grains = {number(scene, "/triaxial/grains"), Basis::spec};
  const double prior = triaxial_step_prior(scene);
  const auto d = dt_ratio_.find(triaxial_law_key(scene));
  j.dt = d != dt_ratio_.end() ? Estimate{prior * mean(d->second.sum, d->second.n), Basis::store_jobs}
                              : Estimate{prior, Basis::prior};
  j.fraction = {1.0, Basis::spec};
  j.throughput = throughput(campaign, scene);
  j.overhead = overhead(campaign);
  const double shear = number(scene, "/triaxial/max_axial_strain") / number(scene, "/triaxial/strain_rate");
  j.steps = shear / j.dt.value + kPriorCompactionSteps;
  j.particle_steps = j.grains.value * j.steps;
  j.wall = j.particle_steps / j.throughput.value + j.overhead.value;
  return j;
}

JobCost CostModel::job(const json& n, const CaseSpec& c, const std::string& campaign) const {
  // A calibration's case is a combination of contact values: its first pressure's scene prices
  // every test of it (the pressure changes neither the grains nor the step).
  if (is_calibration(n)) return triaxial_job(calibration_scene(n, c.index, 0), campaign);
  JobCost j;
  const auto g = grains_.find(grains_key(n, c.sample, c.radius_rm));
  if (g != grains_.end()) {
    j.grains = {mean(g->second.sum, g->second.n), Basis::store_jobs};
  } else {
    double grains = bed_grains(n, c.thickness_rm);
    // The automatic domain crops the sample: its first box's share (a run that fails the lateral
    // check grows its box; the done runs of that radius then tell).
    if (domain_of(n) == "auto") {
      const double share = auto_domain_share(n, c.radius_rm);
      if (std::isfinite(share)) grains *= share;
    }
    j.grains = {grains, Basis::prior};
  }
  const double prior = step_prior(n, c.radius_rm);
  const auto d = dt_ratio_.find(step_law_key(n));
  j.dt = d != dt_ratio_.end() ? Estimate{prior * mean(d->second.sum, d->second.n), Basis::store_jobs}
                              : Estimate{prior, Basis::prior};
  j.fraction = fraction(n, c, campaign);
  j.throughput = case_throughput(campaign, c.index, n);
  j.overhead = overhead(campaign);
  j.steps = j.fraction.value * number(n, "/run/duration") / j.dt.value;
  j.particle_steps = j.grains.value * j.steps;
  j.wall = j.particle_steps / j.throughput.value + j.overhead.value;
  return j;
}

double schedule_wall(const std::vector<double>& walls, int workers) {
  // The slots' free times, earliest on top.
  std::priority_queue<double, std::vector<double>, std::greater<double>> free;
  for (int i = 0; i < std::max(workers, 1); ++i) free.push(0.0);
  double end = 0;
  for (double w : walls) {
    const double t = free.top() + w;
    free.pop();
    free.push(t);
    end = std::max(end, t);
  }
  return end;
}

namespace {

// The stop table of a case size and p_cri, made once (a few thousand exact intervals) and kept:
// a campaign's ETA is asked at every poll.
const common::AdaptiveStop& stop_rule(int locations, double p_cri) {
  static std::mutex mutex;
  static std::map<std::pair<int, double>, common::AdaptiveStop> rules;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::pair(locations, p_cri);
  auto at = rules.find(key);
  if (at == rules.end()) at = rules.emplace(key, common::AdaptiveStop(locations, p_cri)).first;
  return at->second;
}

// The locations an adaptive case is expected to run, from `verdict` (what its verdict's walk
// expects: common::expected_locations) and, with locations.mean_tolerance, at least as many as its
// mean needs: none more once the rule's own half-width over its done `forces` meets the tolerance
// (queue.cpp), else the count of mean_stop.h at their spread pooled with the prior of its radius,
// and more than it has done.
double case_locations(const json& normalized, double verdict, double radius_rm, const std::vector<double>& forces,
                      int locations) {
  const json& l = normalized["locations"];
  if (!l.contains("mean_tolerance") || l["mean_tolerance"].is_null()) return verdict;
  const double tolerance = l["mean_tolerance"].get<double>();
  const int done = int(forces.size());
  if (done >= locations ||
      mean_relative_half_width(summarize(forces), std::size_t(locations), common::kVerdictConfidence) <= tolerance)
    return verdict;
  const int n = mean_stop_locations(case_spread(forces, spread_prior(radius_rm)), locations, tolerance,
                                    common::kVerdictConfidence);
  return std::max(verdict, double(std::max(n, done + 1)));
}

}  // namespace

PlanCost plan_cost(const CostModel& model, const Plan& plan, const std::string& campaign, int workers, int threads) {
  PlanCost p;
  std::vector<double> walls;
  const std::size_t per_case = plan.locations.size();
  for (const CaseSpec& c : plan.cases) {
    CaseCost cc{c, per_case, model.job(plan.normalized, c, campaign), 0};
    const std::vector<double> case_walls(per_case, cc.job.wall);
    cc.wall = schedule_wall(case_walls, workers);
    walls.insert(walls.end(), case_walls.begin(), case_walls.end());
    p.jobs += per_case;
    p.particle_steps += double(per_case) * cc.job.particle_steps;
    p.slot_seconds += double(per_case) * cc.job.wall;
    p.cases.push_back(std::move(cc));
  }
  // Each sample no done job has run on is deposited once, by its first job (a calibration's tests
  // make their own samples: in their runs).
  if (!is_calibration(plan.normalized)) {
    std::set<std::string> seen;
    for (const CaseSpec& c : plan.cases)
      if (!model.deposited(c.sample) && seen.insert(c.sample).second)
        p.depositions.samples.emplace_back(c.sample, model.deposition(plan.normalized, c).value);
  }
  for (const auto& [sample, seconds] : p.depositions.samples) {
    p.depositions.slot_seconds += seconds;
    walls.push_back(seconds);  // scheduled as a job
  }
  p.slot_seconds += p.depositions.slot_seconds;
  p.core_hours = p.slot_seconds * double(std::max(threads, 1)) / 3600;
  p.wall = schedule_wall(walls, workers);
  if (plan.kind == kKindCampaign && plan.normalized["locations"].value("adaptive", false)) {
    AdaptiveBound b;
    const double p_cri = plan.normalized["criteria"]["p_cri"].get<double>();
    b.fewest_bounce = common::fewest_decisive(int(per_case), p_cri, true);
    b.fewest_no_bounce = common::fewest_decisive(int(per_case), p_cri, false);
    if (per_case > 0) {
      b.prior = model.bounce_prior(plan.dimension);
      const double verdict = common::expected_locations(stop_rule(int(per_case), p_cri), 0, 0, b.prior);
      for (const CaseCost& cc : p.cases)
        b.case_expected.push_back(case_locations(plan.normalized, verdict, cc.spec.radius_rm, {}, int(per_case)));
      for (double e : b.case_expected) b.expected_locations += e / double(b.case_expected.size());
    }
    // The cases at their `locations` each (the last one in part), with the depositions.
    auto totals = [&](const std::vector<double>& per) {
      AdaptiveBound::Totals t;
      std::vector<double> jobs;
      for (const auto& [sample, seconds] : p.depositions.samples) jobs.push_back(seconds);
      t.slot_seconds = p.depositions.slot_seconds;
      for (std::size_t i = 0; i < p.cases.size(); ++i) {
        const CaseCost& cc = p.cases[i];
        const double locations = per[i];
        t.particle_steps += locations * cc.job.particle_steps;
        t.slot_seconds += locations * cc.job.wall;
        for (double left = locations; left > 0; left -= 1) jobs.push_back(std::min(left, 1.0) * cc.job.wall);
      }
      t.core_hours = t.slot_seconds * double(std::max(threads, 1)) / 3600;
      t.wall = schedule_wall(jobs, workers);
      return t;
    };
    b.lowest = totals(std::vector<double>(p.cases.size(), double(std::min(b.fewest_bounce, b.fewest_no_bounce))));
    if (b.expected_locations > 0) b.expected = totals(b.case_expected);
    p.adaptive = b;
  }
  return p;
}

bool expected_locations_priced(const json& normalized) {
  if (!normalized.contains("locations") || !normalized.contains("criteria")) return false;
  return normalized["locations"].value("adaptive", false);
}

std::map<int, double> adaptive_claims(const CampaignRow& c, const std::vector<CaseSpec>& cases,
                                      const std::vector<JobRow>& jobs, const common::BetaPrior& prior) {
  std::map<int, double> claims;
  if (!expected_locations_priced(c.normalized) || c.locations < 1) return claims;
  std::map<int, double> radius;
  for (const CaseSpec& cs : cases) radius[cs.index] = cs.radius_rm;
  const double alpha_cri = c.normalized["criteria"]["alpha_cri"].get<double>();
  const common::AdaptiveStop& rule = stop_rule(int(c.locations), c.normalized["criteria"]["p_cri"].get<double>());
  struct State {
    int done = 0, bounced = 0, running = 0, queued = 0;
    std::vector<double> forces;  // max F_boul of the done ones
  };
  std::map<int, State> states;
  for (const JobRow& j : jobs) {
    State& s = states[j.case_index];
    if (j.state == JobState::done) {
      if (j.metrics.is_null()) return {};  // read without metrics: every queued job counts
      ++s.done;
      s.bounced += common::local_bounce(j.metrics, alpha_cri);
      if (const auto f = stop_force(j.metrics)) s.forces.push_back(*f);
    }
    s.running += j.state == JobState::running;
    s.queued += j.state == JobState::queued;
  }
  std::map<std::pair<int, int>, double> walked;  // (done, bounced) -> expected locations: cases share states
  for (const auto& [index, s] : states) {
    if (s.queued == 0 || s.done > rule.locations()) continue;
    const auto [at, fresh] = walked.try_emplace({s.done, s.bounced}, 0.0);
    if (fresh) at->second = common::expected_locations(rule, s.done, s.bounced, prior);
    const auto r = radius.find(index);
    const double expected = r == radius.end() ? double(c.locations)
                                              : case_locations(c.normalized, at->second, r->second, s.forces,
                                                               int(c.locations));
    claims[index] = std::max(0.0, expected - double(s.done + s.running));
  }
  return claims;
}

double remaining_wall(const CostModel& model, const CampaignRow& c, const std::vector<CaseSpec>& cases,
                      const std::vector<JobRow>& jobs, int workers, double now) {
  return remaining_wall(model, c, jobs_spec(c), cases, jobs, workers, now);  // at the pilot's choice once made
}

double remaining_wall(const CostModel& model, const CampaignRow& c, const json& spec,
                      const std::vector<CaseSpec>& cases, const std::vector<JobRow>& jobs, int workers, double now) {
  std::map<int, double> wall_of;  // case -> the wall of one of its jobs
  std::map<int, const CaseSpec*> case_of;
  for (const CaseSpec& cs : cases) {
    wall_of[cs.index] = model.job(spec, cs, c.id).wall;
    case_of[cs.index] = &cs;
  }
  // The samples still to deposit, each by one job: a running one if any, else the first queued.
  std::map<std::string, const JobRow*> depositor;
  if (!is_calibration(c.normalized)) {
    for (const JobState state : {JobState::running, JobState::queued})
      for (const JobRow& j : jobs) {
        const auto cs = case_of.find(j.case_index);
        if (j.state != state || cs == case_of.end() || model.deposited(cs->second->sample)) continue;
        depositor.emplace(cs->second->sample, &j);
      }
  }
  const std::map<int, double> claims =
      adaptive_claims(c, cases, jobs, model.bounce_prior(dimension_of(c.normalized)));
  std::map<int, double> claimed;  // case -> its queued jobs priced so far
  // The running jobs hold their slots first; the queued ones follow about in claim order
  // (queue.cpp: a location of every case before the next location of any).
  std::vector<const JobRow*> order;
  for (const JobRow& j : jobs)
    if (wall_of.count(j.case_index) && (j.state == JobState::queued || j.state == JobState::running))
      order.push_back(&j);
  std::stable_sort(order.begin(), order.end(), [](const JobRow* a, const JobRow* b) {
    const bool ra = a->state == JobState::running, rb = b->state == JobState::running;
    if (ra != rb) return ra;
    return std::pair(a->location, a->case_index) < std::pair(b->location, b->case_index);
  });
  // The slot times the case's done jobs took (run.wall plus the overhead per job): a running job
  // that has run longer than its prediction still has the mean of those longer than it has run.
  const double overhead = model.overhead(c.id).value;
  std::map<int, std::vector<double>> done_times;
  for (const JobRow& j : jobs)
    if (j.state == JobState::done && j.wall > 0) done_times[j.case_index].push_back(j.wall + overhead);
  std::vector<double> walls;
  for (const JobRow* j : order) {
    const CaseSpec& cs = *case_of.at(j->case_index);
    const auto d = depositor.find(cs.sample);
    const bool depositing = d != depositor.end() && d->second == j;
    const double wall = wall_of.at(j->case_index) + (depositing ? model.deposition(spec, cs).value : 0.0);
    if (j->state == JobState::queued) {
      // An adaptive case's queued jobs count for as many as it is expected to claim still, the
      // last one in part; a sample's depositor is priced whole, and counts as one of them.
      const auto expected = claims.find(j->case_index);
      if (expected == claims.end()) {
        walls.push_back(wall);
      } else {
        const double share = depositing ? 1.0 : std::clamp(expected->second - claimed[j->case_index], 0.0, 1.0);
        claimed[j->case_index] += 1;
        if (share > 0) walls.push_back(share * wall);
      }
    }
    if (j->state == JobState::running) {
      const double ran = std::isfinite(j->started_at) ? std::max(0.0, now - j->started_at) : 0.0;
      const auto seen = done_times.find(j->case_index);
      walls.push_back(depositing || seen == done_times.end() ? std::max(0.0, wall - ran)
                                                             : residual_time(seen->second, ran, wall));
    }
  }
  return schedule_wall(walls, workers);
}

double residual_time(const std::vector<double>& times, double ran, double predicted) {
  double sum = 0;
  int longer = 0;
  for (double t : times)
    if (t > ran) sum += t - ran, ++longer;
  if (longer == 0) return std::max(0.0, predicted - ran);
  return sum / longer;
}

}  // namespace talus::orch
