// The cost model (cost_model.h): calibration on done jobs, a job's prediction, a plan's total and
// a campaign's remaining wall.
#include "cost_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "calibration.h"
#include "common/grain_count.h"
#include "common/triaxial.h"
#include "common/verdict_confidence.h"

namespace talus::orch {

using nlohmann::json;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// Whose grain count a run tells: its sample's with the whole box ("fixed"), else the sample's
// cropped around a boulder of that radius.
std::string grains_key(const json& s, const std::string& sample, double radius_rm) {
  const json::json_pointer p("/fidelity/domain");
  const json domain = s.is_object() && s.contains(p) ? s.at(p) : json("fixed");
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
      const double kn = 2 * en * a * b / (a + b), kb = beta * alpha * kn * a * b;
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
  const double grains = number(r.run, "/grains"), steps = number(r.run, "/steps");
  // An impact's run says its grains, a triaxial test's its particle-steps (common/triaxial.h).
  const double work = positive(grains) && positive(steps) ? grains * steps : number(r.run, "/particle_steps");
  if (positive(work) && positive(r.occupancy)) {
    for (Work* w : {&campaign_work_[r.campaign], &store_work_}) {
      w->particle_steps += work;
      w->seconds += r.occupancy;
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
    campaign_fraction_[r.campaign].add(f);
    if (early_stop(r.scene) && positive(radius_rm)) store_fraction_[radius_rm].add(f);
  }
}

Estimate CostModel::throughput(const std::string& campaign) const {
  const auto c = campaign_work_.find(campaign);
  if (!campaign.empty() && c != campaign_work_.end() && c->second.seconds > 0)
    return {c->second.particle_steps / c->second.seconds, Basis::campaign_jobs};
  if (store_work_.seconds > 0) return {store_work_.particle_steps / store_work_.seconds, Basis::store_jobs};
  return {kPriorThroughput, Basis::prior};
}

Estimate CostModel::fraction(const json& normalized, const CaseSpec& cs, const std::string& campaign) const {
  if (!early_stop(normalized)) return {1.0, Basis::spec};
  if (!campaign.empty()) {
    const auto c = case_fraction_.find({campaign, cs.index});
    if (c != case_fraction_.end()) return {mean(c->second.sum, c->second.n), Basis::case_jobs};
    const auto k = campaign_fraction_.find(campaign);
    if (k != campaign_fraction_.end()) return {mean(k->second.sum, k->second.n), Basis::campaign_jobs};
  }
  // The store's runs of the nearest boulder radius by ratio (ties: the smaller radius).
  const Mean* nearest = nullptr;
  double distance = std::numeric_limits<double>::infinity();
  for (const auto& [radius, m] : store_fraction_) {
    const double d = std::abs(std::log(radius / cs.radius_rm));
    if (d < distance) {
      distance = d;
      nearest = &m;
    }
  }
  if (nearest) return {mean(nearest->sum, nearest->n), Basis::store_jobs};
  return {kPriorFraction, Basis::prior};
}

JobCost CostModel::triaxial_job(const json& scene, const std::string& campaign) const {
  JobCost j;
  j.grains = {number(scene, "/triaxial/grains"), Basis::spec};
  const double prior = triaxial_step_prior(scene);
  const auto d = dt_ratio_.find(triaxial_law_key(scene));
  j.dt = d != dt_ratio_.end() ? Estimate{prior * mean(d->second.sum, d->second.n), Basis::store_jobs}
                              : Estimate{prior, Basis::prior};
  j.fraction = {1.0, Basis::spec};
  j.throughput = throughput(campaign);
  const double shear = number(scene, "/triaxial/max_axial_strain") / number(scene, "/triaxial/strain_rate");
  j.steps = shear / j.dt.value + kPriorCompactionSteps;
  j.particle_steps = j.grains.value * j.steps;
  j.wall = j.particle_steps / j.throughput.value;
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
    const double rm = number(n, "/medium/mean_radius");
    const int dimension = number(n, "/dimension") == 2 ? 2 : 3;  // the schema's default: 3
    j.grains = {common::estimated_grains(dimension, number(n, "/medium/length"),
                                         number(n, "/medium/width"), c.thickness_rm * rm, rm,
                                         number(n, "/medium/radius_spread")),
                Basis::prior};
  }
  const double prior = step_prior(n, c.radius_rm);
  const auto d = dt_ratio_.find(step_law_key(n));
  j.dt = d != dt_ratio_.end() ? Estimate{prior * mean(d->second.sum, d->second.n), Basis::store_jobs}
                              : Estimate{prior, Basis::prior};
  j.fraction = fraction(n, c, campaign);
  j.throughput = throughput(campaign);
  j.steps = j.fraction.value * number(n, "/run/duration") / j.dt.value;
  j.particle_steps = j.grains.value * j.steps;
  j.wall = j.particle_steps / j.throughput.value;
  return j;
}

double schedule_wall(const std::vector<double>& walls, int workers) {
  double sum = 0, longest = 0;
  for (double w : walls) {
    sum += w;
    longest = std::max(longest, w);
  }
  return std::max(sum / double(std::max(workers, 1)), longest);
}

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
  p.core_hours = p.slot_seconds * double(std::max(threads, 1)) / 3600;
  p.wall = schedule_wall(walls, workers);
  if (plan.kind == kKindCampaign && plan.normalized["locations"].value("adaptive", false)) {
    AdaptiveBound b;
    const double p_cri = plan.normalized["criteria"]["p_cri"].get<double>();
    b.fewest_bounce = common::fewest_decisive(int(per_case), p_cri, true);
    b.fewest_no_bounce = common::fewest_decisive(int(per_case), p_cri, false);
    const std::size_t k = std::size_t(std::min(b.fewest_bounce, b.fewest_no_bounce));
    std::vector<double> fewest;
    for (const CaseCost& cc : p.cases) {
      b.particle_steps += double(k) * cc.job.particle_steps;
      b.slot_seconds += double(k) * cc.job.wall;
      fewest.insert(fewest.end(), k, cc.job.wall);
    }
    b.core_hours = b.slot_seconds * double(std::max(threads, 1)) / 3600;
    b.wall = schedule_wall(fewest, workers);
    p.adaptive = b;
  }
  return p;
}

double remaining_wall(const CostModel& model, const CampaignRow& c, const std::vector<CaseSpec>& cases,
                      const std::vector<JobRow>& jobs, int workers, double now) {
  std::map<int, double> wall_of;  // case -> the wall of one of its jobs
  for (const CaseSpec& cs : cases) wall_of[cs.index] = model.job(c.normalized, cs, c.id).wall;
  std::vector<double> walls;
  for (const JobRow& j : jobs) {
    const auto w = wall_of.find(j.case_index);
    if (w == wall_of.end()) continue;
    if (j.state == JobState::queued) walls.push_back(w->second);
    if (j.state == JobState::running)
      walls.push_back(std::max(0.0, w->second - (std::isfinite(j.started_at) ? now - j.started_at : 0.0)));
  }
  return schedule_wall(walls, workers);
}

}  // namespace talus::orch
