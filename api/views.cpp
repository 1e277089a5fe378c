// The JSON rows of campaigns, jobs, attempts, workers, cases and locations (views.h).
#include "views.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/bouncing.h"
#include "common/metrics.h"
#include "common/numbers.h"
#include "common/protocol.h"
#include "common/validity.h"
#include "fidelity_view.h"
#include "slurm.h"

namespace talus::api {

using common::json_number;
using orch::JobState;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The stored metrics a location row shows as they are.
const char* const kLocationMetrics[] = {"t_prime",         "weight",            "max_f_boul",     "rebound_velocity",
                                        "max_penetration", "final_penetration", "impact_duration"};

// Seconds until every pending job is done, by the cost model (orch::remaining_wall): 0 when none
// is pending, null (eta_reason says why) while the campaign pilots, when it is cancelled, or when
// the model was not asked.
json eta_seconds(const orch::CampaignRow& c, const CampaignActivity& a) {
  if (a.pilot) return nullptr;
  if (c.counts.pending() == 0) return 0.0;
  if (c.cancelled || !std::isfinite(a.remaining_wall)) return nullptr;
  return a.remaining_wall;
}

// Why eta_seconds is null; null when it is a number.
json eta_reason(const orch::CampaignRow& c, const CampaignActivity& a) {
  if (a.pilot)
    return "piloting: the campaign's jobs are planned once its pilot studies have chosen their fidelity "
           "(progress.pilot counts the pilot's runs; the dry run prices the jobs at the pilot's reference)";
  if (c.counts.pending() == 0) return nullptr;
  if (c.cancelled) return "cancelled";
  if (!std::isfinite(a.remaining_wall)) return "the cost model was not asked";
  return nullptr;
}

// Where the ETA's constants came from: "store" (with how many done jobs, and whether the
// throughput is the campaign's own) or "prior"; null without an ETA.
json eta_model(const CampaignActivity& a) {
  if (!std::isfinite(a.remaining_wall)) return nullptr;
  return {{"source", a.model_jobs > 0 ? "store" : "prior"},
          {"done_jobs", a.model_jobs},
          {"throughput", orch::basis_name(a.model_rate.basis)},
          {"locations", a.expected_locations ? "expected" : "all"}};
}

json basis_json(const orch::JobCost& j) {
  return {{"grains", orch::basis_name(j.grains.basis)},
          {"dt", orch::basis_name(j.dt.basis)},
          {"fraction", orch::basis_name(j.fraction.basis)},
          {"throughput", orch::basis_name(j.throughput.basis)},
          {"overhead", orch::basis_name(j.overhead.basis)}};
}

// The samples a plan deposits before their jobs run (none that a done job has run on).
json depositions_json(const orch::DepositionCost& d) {
  json samples = json::array();
  for (const auto& [key, seconds] : d.samples) samples.push_back({{"sample", key}, {"slot_seconds", json_number(seconds)}});
  return {{"samples", samples}, {"slot_seconds", json_number(d.slot_seconds)}};
}

json totals_json(const orch::AdaptiveBound::Totals& t) {
  return {{"particle_steps", json_number(t.particle_steps)},
          {"core_hours", json_number(t.core_hours)},
          {"wall_seconds", json_number(t.wall)},
          {"slot_seconds", json_number(t.slot_seconds)}};
}

json case_cost_json(const orch::CaseCost& c, int threads) {
  const orch::JobCost& j = c.job;
  const double jobs = double(c.jobs);
  return {{"case", c.spec.index},
          {"radius_rm", c.spec.radius_rm},
          {"thickness_rm", c.spec.thickness_rm},
          {"sample", c.spec.sample},
          {"jobs", c.jobs},
          {"grains", json_number(j.grains.value)},
          {"dt", json_number(j.dt.value)},
          {"fraction", json_number(j.fraction.value)},
          {"steps", json_number(j.steps)},
          {"job_particle_steps", json_number(j.particle_steps)},
          {"job_overhead_seconds", json_number(j.overhead.value)},
          {"job_wall_seconds", json_number(j.wall)},
          {"particle_steps", json_number(jobs * j.particle_steps)},
          {"core_hours", json_number(jobs * j.wall * threads / 3600)},
          {"wall_seconds", json_number(c.wall)},
          {"basis", basis_json(j)}};
}

}  // namespace

CampaignActivity campaign_activity(const orch::CampaignRow& c, const orch::Backend* backend,
                                   const orch::Estimate& model_rate, std::optional<orch::Counts> pilot) {
  CampaignActivity a;
  a.model_rate = model_rate;
  a.pilot = pilot;
  const double stand_in = std::isfinite(model_rate.value) ? model_rate.value : 0.0;
  auto ours = [&](const std::string& campaign) {
    return campaign == c.id || (pilot && std::find(c.pilots.begin(), c.pilots.end(), campaign) != c.pilots.end());
  };
  if (backend) {
    a.workers = double(backend->size());
    for (const auto& [job, l] : backend->live())
      if (ours(l.campaign)) {
        a.live_rate += l.rate > 0 ? l.rate : stand_in;
        ++a.live_jobs;
      }
  }
  // Jobs the store has running that the backend does not list (yet): at the model's pace too.
  const std::int64_t running = c.counts.running + (pilot ? pilot->running : 0);
  if (running > a.live_jobs) a.live_rate += double(running - a.live_jobs) * stand_in;
  a.mean_job_wall = c.counts.done > 0 ? c.done_wall / double(c.counts.done) : kNaN;
  return a;
}

json verbatim_spec(const orch::CampaignRow& c) {
  try {
    return json::parse(c.spec);
  } catch (const json::exception&) {
    return c.spec;  // stored as received: show it as text
  }
}

json progress_json(const orch::Counts& n) {
  const std::int64_t total = n.total();
  return {{"total", total},
          {"done", n.done},
          {"running", n.running},
          {"queued", n.queued},
          {"failed", n.failed},
          {"cancelled", n.cancelled},
          {"fraction", total > 0 ? double(n.done + n.failed + n.cancelled) / double(total) : 1.0}};
}

json campaign_json(const orch::CampaignRow& c, const CampaignActivity& a, bool full) {
  const orch::Counts& n = c.counts;
  const double measured_rate = c.done_wall > 0 ? c.done_particle_steps / c.done_wall : kNaN;
  json progress = progress_json(n);
  if (a.pilot) {
    progress["fraction"] = nullptr;  // no job planned yet: nothing is a fraction of what is to come
    progress["pilot"] = progress_json(*a.pilot);
  }
  const bool running = n.running > 0 || (a.pilot && a.pilot->running > 0);
  json j = {{"id", c.id},
            {"kind", c.kind},
            {"name", c.name},
            {"state", c.state()},
            {"created", c.created},
            {"updated", c.updated},
            {"hash", c.hash},
            {"cases", c.cases},
            {"locations", c.locations},
            {"progress", progress},
            {"rate",
             {{"particle_steps_per_s", json_number(running ? a.live_rate : measured_rate)},
              {"measured_particle_steps_per_s", json_number(measured_rate)},
              {"model_particle_steps_per_s", json_number(a.model_rate.value)},
              {"mean_job_wall", json_number(a.mean_job_wall)}}},
            {"eta_seconds", eta_seconds(c, a)},
            {"eta_model", eta_model(a)},
            {"eta_reason", eta_reason(c, a)},
            {"fidelity", fidelity_brief(c)}};
  if (full) {
    j["spec"] = verbatim_spec(c);
    j["normalized"] = c.normalized;
    const std::string at = "/v1/campaigns/" + c.id;
    j["links"] = c.kind == orch::kKindCalibration
                     ? json{{"calibration", at + "/calibration"}, {"jobs", at + "/jobs"}, {"fidelity", at + "/fidelity"}}
                     : json{{"diagram", at + "/diagram"},
                            {"cases", at + "/cases"},
                            {"jobs", at + "/jobs"},
                            {"fidelity", at + "/fidelity"}};
  }
  return j;
}

json plan_cost_json(const orch::Plan& plan, const orch::PlanCost& cost, const orch::CostModel& model, int workers,
                    int threads) {
  json cases = json::array();
  for (std::size_t i = 0; i < cost.cases.size(); ++i) {
    cases.push_back(case_cost_json(cost.cases[i], threads));
    if (cost.adaptive && i < cost.adaptive->case_expected.size())
      cases.back()["expected_locations"] = json_number(cost.adaptive->case_expected[i]);
  }
  const orch::Estimate rate = model.throughput("", plan.normalized);
  return {{"dry_run", true},
          {"name", plan.normalized.value("name", "")},
          {"hash", plan.hash},
          {"dimension", plan.dimension},
          {"cases", plan.cases.size()},
          {"locations", plan.locations.size()},
          {"jobs", cost.jobs},
          {"workers", workers},
          {"threads_per_worker", threads},
          {"total",
           {{"particle_steps", json_number(cost.particle_steps)},
            {"core_hours", json_number(cost.core_hours)},
            {"wall_seconds", json_number(cost.wall)},
            {"slot_seconds", json_number(cost.slot_seconds)},
            {"depositions", depositions_json(cost.depositions)}}},
          {"adaptive", cost.adaptive ? json{{"fewest_locations_bounce", cost.adaptive->fewest_bounce},
                                            {"fewest_locations_no_bounce", cost.adaptive->fewest_no_bounce},
                                            {"lowest", totals_json(cost.adaptive->lowest)},
                                            {"expected_locations", cost.adaptive->expected_locations > 0
                                                                       ? json(cost.adaptive->expected_locations)
                                                                       : json(nullptr)},
                                            {"expected", cost.adaptive->expected_locations > 0
                                                             ? totals_json(cost.adaptive->expected)
                                                             : json(nullptr)},
                                            {"bounce_prior",
                                             {{"a", cost.adaptive->prior.a},
                                              {"b", cost.adaptive->prior.b},
                                              {"cases", cost.adaptive->prior.cases},
                                              {"source", cost.adaptive->prior.cases > 0 ? "store" : "jeffreys"}}},
                                            {"note", "lowest: every case decided at its fewest locations; expected: "
                                                     "every case at the locations it is expected to run before any "
                                                     "result (bounce_prior: a Beta law of its bounce probability, "
                                                     "fitted to the store's cases of the dimension or Jeffreys's; with "
                                                     "mean_tolerance at least what its mean needs at the spread "
                                                     "prior of its radius, per case in per_case), as the ETA "
                                                     "starts; total: every location run"}}
                                      : json(nullptr)},
          {"per_case", cases},
          {"model",
           {{"source", model.done_jobs() > 0 ? "store" : "prior"},
            {"done_jobs", model.done_jobs()},
            {"throughput",
             {{"particle_steps_per_s", json_number(rate.value)}, {"basis", orch::basis_name(rate.basis)}}},
            {"priors",
             {{"throughput", {{"2d", orch::kPriorThroughput2d}, {"3d", orch::kPriorThroughput3d}}},
              {"overhead_seconds", orch::kPriorOverhead},
              {"deposition_seconds_per_grain", {{"2d", orch::kPriorDepositionPerGrain2d}, {"3d", orch::kPriorDepositionPerGrain3d}}},
              {"fraction", {{"2d", orch::kPriorFraction2d}, {"3d", orch::kPriorFraction3d}, {"without_early_stop", 1}}},
              {"dt", "MODEL.md 3 on the spec: f x the smallest sqrt(m / k_n), sqrt(I / k_b) of the smallest grain and "
                     "the boulder against the largest grain, the boulder and a wall"},
              {"grains", "common::estimated_grains (the solid fraction of the layer over the grain volume); on the "
                         "automatic domain times its first box's share of the sample's box (common::first_box_side)"},
              {"triaxial",
               {{"grains", "the scene's triaxial.grains"},
                {"dt", "MODEL.md 3 on the grains alone: f x the smallest sqrt(m / k_n), sqrt(I / k_b) of the smallest "
                       "grain against the largest grain and a wall"},
                {"steps", "(max_axial_strain / strain_rate) / dt + compaction_steps"},
                {"compaction_steps", orch::kPriorCompactionSteps}}}}}}},
          {"normalized", plan.normalized}};
}

json job_error_json(const orch::JobRow& j) {
  if (!j.error_code) return nullptr;
  return {{"code", *j.error_code}, {"message", j.error_message.value_or("")}};
}

json batch_json(const std::optional<orch::BatchTask>& b) {
  if (!b) return nullptr;
  auto text = [](const std::string& v) { return v.empty() ? json(nullptr) : json(v); };
  return {{"job_id", b->batch_job},
          {"task", b->task},
          {"id", orch::slurm_task_id(b->batch_job, b->task)},
          {"submitted_at", json_number(b->submitted)},
          {"node", text(b->node)},
          {"state", text(b->state)},
          {"seen_at", json_number(b->seen)}};
}

// The backend an attempt ran on: the one of its batch task, else the local pool once started.
json backend_json(const std::optional<orch::BatchTask>& b, bool started) {
  if (b) return orch::kSlurmBackend;
  return started ? json(orch::kLocalBackend) : json(nullptr);
}

json job_json(const orch::JobRow& j) {
  return {{"id", j.id},
          {"campaign", j.campaign},
          {"case", j.case_index},
          {"location", j.location},
          {"x", j.x},
          {"y", j.y},
          {"sample", j.sample},
          {"state", orch::state_name(j.state)},
          {"attempts", j.attempts},
          {"worker", j.worker ? json(*j.worker) : json(nullptr)},
          {"backend", backend_json(j.batch, j.worker.has_value())},
          {"slurm", batch_json(j.batch)},
          {"queued_at", json_number(j.queued_at)},
          {"started_at", json_number(j.started_at)},
          {"finished_at", json_number(j.finished_at)},
          {"wall", json_number(j.wall)},
          {"error", job_error_json(j)}};
}

json job_validity_json(const orch::JobRow& j) {
  if (j.state == JobState::done) return common::validity_json(common::validity_flags(j.metrics));
  if (j.state == JobState::failed && j.error_code == protocol::name(protocol::ErrorCode::outside_validity)) {
    const std::string message = j.error_message.value_or("");
    return common::validity_json({{common::exceeded_limit(message).value_or(common::kOverlap), message}});
  }
  return nullptr;
}

json attempt_json(const orch::Attempt& a) {
  return {{"attempt", a.attempt},  {"started", json_number(a.started)}, {"finished", json_number(a.finished)},
          {"worker", a.worker},    {"outcome", a.outcome},              {"code", a.code},
          {"message", a.message},  {"backend", backend_json(a.batch, true)}, {"slurm", batch_json(a.batch)}};
}

json live_json(const orch::Live& l) {
  return {{"phase", l.phase}, {"fraction", l.fraction}, {"time", l.time}, {"particle_steps_per_s", l.rate},
          {"wall", l.wall}};
}

json worker_json(const orch::SlotStatus& s) {
  auto if_busy = [&s](json v) { return s.busy ? v : json(nullptr); };
  return {{"slot", s.slot},
          {"pid", s.pid > 0 ? json(s.pid) : json(nullptr)},
          {"busy", s.busy},
          {"sample", s.sample.empty() ? json(nullptr) : json(s.sample)},
          {"engine", s.engine},
          {"starts", s.restarts},
          {"job", if_busy(s.live.job)},
          {"attempt", if_busy(s.live.attempt)},
          {"phase", if_busy(s.live.phase)},
          {"fraction", if_busy(s.live.fraction)},
          {"particle_steps_per_s", if_busy(s.live.rate)},
          {"slurm", s.task.empty() ? json(nullptr)
                                   : json{{"task", s.task}, {"state", s.task_state},
                                          {"node", s.node.empty() ? json(nullptr) : json(s.node)}}}};
}

json case_row(const orch::CaseResult& r, const std::vector<orch::JobRow>& jobs) {
  json row = orch::case_json(r);
  row["sample"] = r.spec.sample;
  row["done"] = r.counts.done;
  json m = json::object();
  for (const char* name : kCaseMetrics) m[name] = orch::summary_json(orch::case_summary(jobs, r.spec.index, name));
  row["metrics"] = m;
  return row;
}

json location_row(const orch::JobRow& j, double alpha_cri) {
  json row = job_json(j);
  const bool done = j.state == JobState::done;
  row["bounced"] = done ? json(common::local_bounce(j.metrics, alpha_cri)) : json(nullptr);
  row["min_window_force"] = json_number(done ? common::smallest_window(common::window_forces(j.metrics)) : kNaN);
  const json m = done ? common::undefined_as_null(j.metrics) : json::object();
  for (const char* name : kLocationMetrics) row[name] = m.is_object() && m.contains(name) ? m[name] : json(nullptr);
  row["undefined"] = m.is_object() ? m.value(common::kUndefinedReasons, json::object()) : json::object();
  row["validity"] = job_validity_json(j);
  return row;
}

}  // namespace talus::api
