// The queue transitions (queue.h): each public function is one BEGIN IMMEDIATE transaction on
// the write connection. State names are bound from job_state.h, never spelled in the SQL.
#include "queue.h"

#include <algorithm>
#include <limits>
#include <map>
#include <sstream>

#include "common/adaptive_walk.h"
#include "common/bouncing.h"
#include "common/protocol.h"
#include "common/scene_hash.h"
#include "common/verdict_confidence.h"
#include "compression.h"
#include "database.h"
#include "mean_stop.h"
#include "stats.h"

namespace talus::orch {

namespace {

const char* name(JobState s) { return state_name(s); }
const char* name(Outcome o) { return outcome_name(o); }

// The rows a submit inserts, campaign or study alike.
constexpr const char* kInsertJob =
    "INSERT INTO jobs(id, campaign, campaign_seq, case_idx, location, x, y, sample, scene, scene_hash, state, "
    "queued_at, rank) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)";
constexpr const char* kInsertSample =
    "INSERT INTO samples(key, dimension, thickness_rm, medium) VALUES (?,?,?,?) ON CONFLICT(key) DO NOTHING";

const std::string kCancelledCode = protocol::name(protocol::ErrorCode::cancelled);

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

// The running attempt `attempt` of `job`, or nullopt when that attempt is not the running one.
struct RunningAttempt {
  double started = std::numeric_limits<double>::quiet_NaN();
  std::optional<std::string> worker;
  std::string sample, campaign;
  bool cancelled = false;  // its campaign was cancelled
};

std::optional<RunningAttempt> running_attempt(sql::Connection& db, const std::string& job, int attempt) {
  auto q = db.prepare(
      "SELECT j.started_at, j.worker, j.sample, c.id, c.cancelled FROM jobs j JOIN campaigns c ON c.id = j.campaign "
      "WHERE j.id = ? AND j.state = ? AND j.attempts = ?");
  q.bind_all(job, name(JobState::running), attempt);
  if (!q.step()) return std::nullopt;
  return RunningAttempt{q.real(0), q.optional_text(1), q.text(2), q.text(3), q.integer(4) != 0};
}

void log_attempt(sql::Connection& db, const std::string& job, int attempt, double started, double now,
                 const std::optional<std::string>& worker, Outcome outcome, const std::string& code,
                 const std::string& message) {
  db.prepare("INSERT INTO attempts(job, attempt, started, finished, worker, outcome, code, message) "
             "VALUES (?,?,?,?,?,?,?,?)")
      .bind_all(job, attempt, started, now, worker, name(outcome), code, message)
      .run();
}

// Adaptive locations (campaign spec locations.adaptive): the case of `job` stops adding
// locations once its verdict at the campaign's own criteria is known (common::adaptive_verdict,
// the rule the ETA's walk plays too), its queued locations ending cancelled: with kNotNeeded when
// the verdict is significant, with kSettled when the locations still to come (queued and
// running) cannot change the verdict of all the case's locations whatever they give. The second
// is exact: the verdict shown is the one every location would give; running ones finish and
// keep it.
void stop_when_decided(sql::Connection& db, const std::string& campaign, const std::string& job, double now) {
  json normalized;
  std::int64_t locations = 0;
  {
    auto q = db.prepare("SELECT normalized, n_locations, kind FROM campaigns WHERE id = ?");
    q.bind_all(campaign);
    if (!q.step() || q.text(2) != kKindCampaign) return;
    normalized = json::parse(q.text(0));
    locations = q.integer(1);
  }
  if (!normalized["locations"].value("adaptive", false)) return;
  const double alpha_cri = normalized["criteria"]["alpha_cri"].get<double>();
  const double p_cri = normalized["criteria"]["p_cri"].get<double>();
  std::int64_t case_idx = 0;
  {
    auto q = db.prepare("SELECT case_idx FROM jobs WHERE id = ?");
    q.bind_all(job);
    if (!q.step()) return;
    case_idx = q.integer(0);
  }
  int done = 0, bounced = 0, pending = 0;
  std::vector<double> forces;  // max F_boul of the done locations, for locations.mean_tolerance
  {
    auto q = db.prepare("SELECT r.metrics FROM jobs j JOIN results r ON r.job = j.id "
                        "WHERE j.campaign = ? AND j.case_idx = ? AND j.state = ?");
    q.bind_all(campaign, case_idx, name(JobState::done));
    while (q.step()) {
      ++done;
      const json metrics = json::parse(q.text(0));
      if (common::local_bounce(metrics, alpha_cri)) ++bounced;
      if (const auto f = stop_force(metrics)) forces.push_back(*f);
    }
  }
  {
    auto q = db.prepare("SELECT count(*) FROM jobs WHERE campaign = ? AND case_idx = ? AND state IN (?, ?)");
    q.bind_all(campaign, case_idx, name(JobState::queued), name(JobState::running));
    q.step();
    pending = int(q.integer(0));
  }
  const common::AdaptiveVerdict verdict = common::adaptive_verdict(bounced, done, pending, int(locations), p_cri);
  if (verdict == common::AdaptiveVerdict::open || pending == 0) return;
  const bool bounce = common::global_bounce(bounced, done, p_cri);
  std::ostringstream why;
  why << "not run: the case's verdict (" << (bounce ? "bounce" : "no bounce") << ", " << bounced << " of " << done
      << " locations) ";
  const char* code = nullptr;
  if (verdict == common::AdaptiveVerdict::significant) {
    const common::VerdictConfidence v = common::verdict_confidence(bounced, done, int(locations), p_cri);
    code = kNotNeeded;
    why << "was significant after " << done << " of " << locations << " locations (interval [" << v.interval.low
        << ", " << v.interval.high << "] of the bounce probability at " << v.look_level << " per look, " << v.level
        << " over all, against p_cri " << p_cri << ")";
  } else {
    code = kSettled;
    why << "was settled after " << done << " of " << locations << " locations: whatever the " << pending
        << " still to come give, " << (bounce ? "at least " : "at most ") << (bounce ? bounced : bounced + pending)
        << " of " << done + pending << " bounce, " << (bounce ? "at or above" : "below") << " p_cri " << p_cri;
  }
  // With locations.mean_tolerance the cell's mean max F_boul must be known too: against the mean
  // over every location the case can still have (those done and those to come).
  const double tolerance = normalized["locations"].value("mean_tolerance", 0.0);
  if (tolerance > 0) {
    const double w = mean_relative_half_width(summarize(forces), forces.size() + std::size_t(pending),
                                              common::kVerdictConfidence);
    if (!(w <= tolerance)) return;
    why << "; its mean max F_boul over them within " << 100 * w << " % of the mean over all its locations (at most "
        << 100 * tolerance << " %, at " << common::kVerdictConfidence << ")";
  }
  db.prepare("UPDATE jobs SET state = ?, finished_at = ?, error_code = ?, error_message = ? "
             "WHERE campaign = ? AND case_idx = ? AND state = ?")
      .bind_all(name(JobState::cancelled), now, code, why.str(), campaign, case_idx, name(JobState::queued))
      .run();
}

// Back to the queue without counting the attempt (talusd, not the run, stopped it).
void requeue_uncounted(sql::Connection& db, const std::string& job) {
  db.prepare("UPDATE jobs SET state = ?, attempts = max(attempts - 1, 0), not_before = 0, worker = NULL, "
             "started_at = NULL WHERE id = ?")
      .bind_all(name(JobState::queued), job)
      .run();
}

void touch_campaign(sql::Connection& db, const std::string& campaign, double now) {
  db.prepare("UPDATE campaigns SET updated = ? WHERE id = ?").bind_all(now, campaign).run();
}

// The next campaign number: AUTOINCREMENT never reuses a seq, even of a deleted row, so follow
// sqlite_sequence too.
std::int64_t next_campaign_seq(sql::Connection& db) {
  auto q = db.prepare("SELECT coalesce(max(seq), 0) + 1 FROM campaigns");
  q.step();
  std::int64_t seq = q.integer(0);
  auto s = db.prepare("SELECT seq + 1 FROM sqlite_sequence WHERE name = 'campaigns'");
  if (s.step()) seq = std::max(seq, s.integer(0));
  return seq;
}

// The campaign's row and cases (its jobs: insert_jobs).
void insert_campaign(sql::Connection& db, const std::string& id, std::int64_t seq, const std::string& verbatim,
                     const Plan& plan, double now) {
  db.prepare("INSERT INTO campaigns(seq, id, name, hash, cancelled, created, updated, spec, normalized, "
             "n_cases, n_locations, kind) VALUES (?,?,?,?,0,?,?,?,?,?,?,?)")
      .bind_all(seq, id, plan.normalized.value("name", std::string()), plan.hash, now, now, verbatim,
                plan.normalized.dump(), plan.cases.size(), plan.locations.size(), plan.kind)
      .run();
  auto ins_case = db.prepare("INSERT INTO cases(campaign, idx, radius_rm, thickness_rm, sample) VALUES (?,?,?,?,?)");
  for (const CaseSpec& c : plan.cases) {
    ins_case.bind_all(id, c.index, c.radius_rm, c.thickness_rm, c.sample).run();
    ins_case.reset();
  }
}

// One queued job per case and location, with the scenes of `plan`, and their samples (a case
// without one, a calibration's, prepares its own in each job: no samples row).
void insert_jobs(sql::Connection& db, const std::string& id, std::int64_t seq, const Plan& plan, double now) {
  auto ins_job = db.prepare(kInsertJob);
  auto ins_sample = db.prepare(kInsertSample);
  for (const CaseSpec& c : plan.cases) {
    if (!c.sample.empty()) {
      ins_sample.bind_all(c.sample, plan.dimension, c.thickness_rm, plan.normalized["medium"].dump()).run();
      ins_sample.reset();
    }
    for (const LocationSpec& l : plan.locations) {
      const std::string job = id + "-" + std::to_string(c.index) + "-" + std::to_string(l.index);
      const json scene = job_scene(plan, c, l);
      ins_job.bind_all(job, id, seq, c.index, l.index, l.x, l.y, c.sample, scene.dump(), common::scene_hash(scene),
                       name(JobState::queued), now, l.rank)
          .run();
      ins_job.reset();
    }
  }
}

// The live (not cancelled) row of that kind and content hash, if any.
std::string live_with_hash(sql::Connection& db, const char* kind, const std::string& hash) {
  auto q = db.prepare("SELECT id FROM campaigns WHERE hash = ? AND kind = ? AND cancelled = 0");
  q.bind_all(hash, kind);
  return q.step() ? q.text(0) : std::string();
}

// A done job of any campaign or study whose scene has this content hash (the earliest), or "".
std::string done_job_with_scene(sql::Connection& db, const std::string& scene_hash) {
  auto q = db.prepare("SELECT id FROM jobs WHERE scene_hash = ? AND state = ? ORDER BY finished_at, id LIMIT 1");
  q.bind_all(scene_hash, name(JobState::done));
  return q.step() ? q.text(0) : std::string();
}

// The study's row, its runs, and a queued job for each run no stored done job answers. A run's
// job is <study>-<run>-<location>: run the index in plan.runs (its case_idx), location the index
// of its impact location in the base's list. Returns how many runs were
// answered by stored jobs.
std::int64_t insert_study(sql::Connection& db, const std::string& id, std::int64_t seq, const std::string& verbatim,
                          const common::StudyPlan& plan, double now) {
  db.prepare("INSERT INTO campaigns(seq, id, name, hash, cancelled, created, updated, spec, normalized, "
             "n_cases, n_locations, kind) VALUES (?,?,?,?,0,?,?,?,?,?,?,?)")
      .bind_all(seq, id, plan.normalized.value("name", std::string()), plan.hash, now, now, verbatim,
                plan.normalized.dump(), plan.variants.size(), plan.runs.size(), kKindStudy)
      .run();
  std::map<std::string, int> location_of;
  for (const common::StudyVariant& v : plan.variants)
    for (std::size_t i = 0; i < v.scenes.size(); ++i) location_of.emplace(v.scenes[i], v.locations[i].index);
  auto ins_run = db.prepare("INSERT INTO study_runs(study, scene_hash, job) VALUES (?,?,?)");
  auto ins_job = db.prepare(kInsertJob);
  auto ins_sample = db.prepare(kInsertSample);
  std::int64_t reused = 0;
  for (std::size_t k = 0; k < plan.runs.size(); ++k) {
    const std::string& hash = plan.runs[k];
    std::string job = done_job_with_scene(db, hash);
    if (!job.empty()) {
      ++reused;
    } else {
      const json& scene = plan.scenes.at(hash);
      const int dimension = scene.at("dimension").get<int>();
      const json& medium = scene.at("medium");
      const double thickness = medium.at("thickness_rm").get<double>();
      const std::string sample = sample_key(dimension, medium, thickness, scene.value("deposition", json::object()));
      json sample_medium = medium;
      sample_medium.erase("thickness_rm");
      ins_sample.bind_all(sample, dimension, thickness, sample_medium.dump()).run();
      ins_sample.reset();
      const json& boulder = scene.at("boulder");
      job = id + "-" + std::to_string(k) + "-" + std::to_string(location_of.at(hash));
      ins_job.bind_all(job, id, seq, int(k), location_of.at(hash), boulder.value("x", 0.0), boulder.value("y", 0.0),
                       sample, scene.dump(), hash, name(JobState::queued), now, location_of.at(hash))
          .run();
      ins_job.reset();
    }
    ins_run.bind_all(id, hash, job).run();
    ins_run.reset();
  }
  return reused;
}

}  // namespace

Submitted Queue::submit(const std::string& verbatim, const Plan& plan) {
  auto db = db_.write();
  sql::Transaction t(*db);
  Submitted out;
  out.id = live_with_hash(*db, plan.kind.c_str(), plan.hash);
  if (out.id.empty()) {
    const std::int64_t seq = next_campaign_seq(*db);
    out.id = "c" + std::to_string(seq);
    out.created = true;
    const double now = now_seconds();
    insert_campaign(*db, out.id, seq, verbatim, plan, now);
    insert_jobs(*db, out.id, seq, plan, now);
  }
  t.commit();
  return out;
}

Submitted Queue::submit_piloted(const std::string& verbatim, const Plan& plan,
                                const std::vector<std::pair<std::string, common::StudyPlan>>& pilot) {
  auto db = db_.write();
  sql::Transaction t(*db);
  Submitted out;
  out.id = live_with_hash(*db, kKindCampaign, plan.hash);
  if (out.id.empty()) {
    const double now = now_seconds();
    const std::int64_t seq = next_campaign_seq(*db);
    out.id = "c" + std::to_string(seq);
    out.created = true;
    insert_campaign(*db, out.id, seq, verbatim, plan, now);
    auto ins_pilot = db->prepare("INSERT OR IGNORE INTO pilots(campaign, study) VALUES (?,?)");
    for (const auto& [study_verbatim, study] : pilot) {
      std::string sid = live_with_hash(*db, kKindStudy, study.hash);
      if (sid.empty()) {
        const std::int64_t sseq = next_campaign_seq(*db);
        sid = "st" + std::to_string(sseq);
        out.reused += insert_study(*db, sid, sseq, study_verbatim, study, now);
      }
      ins_pilot.bind_all(out.id, sid).run();
      ins_pilot.reset();
    }
  }
  t.commit();
  return out;
}

bool Queue::start_piloted(const std::string& campaign, const Plan& chosen, const json& choice) {
  auto db = db_.write();
  sql::Transaction t(*db);
  std::int64_t seq = 0;
  {
    auto q = db->prepare("SELECT seq FROM campaigns WHERE id = ? AND cancelled = 0 AND fidelity IS NULL "
                         "AND EXISTS (SELECT 1 FROM pilots WHERE campaign = ?)");
    q.bind_all(campaign, campaign);
    if (!q.step()) return false;
    seq = q.integer(0);
  }
  const double now = now_seconds();
  insert_jobs(*db, campaign, seq, chosen, now);
  db->prepare("UPDATE campaigns SET fidelity = ?, updated = ? WHERE id = ?").bind_all(dump(choice), now, campaign).run();
  t.commit();
  return true;
}

Submitted Queue::submit_study(const std::string& verbatim, const common::StudyPlan& plan) {
  auto db = db_.write();
  sql::Transaction t(*db);
  Submitted out;
  out.id = live_with_hash(*db, kKindStudy, plan.hash);
  if (out.id.empty()) {
    const std::int64_t seq = next_campaign_seq(*db);
    out.id = "st" + std::to_string(seq);
    out.created = true;
    out.reused = insert_study(*db, out.id, seq, verbatim, plan, now_seconds());
  }
  t.commit();
  return out;
}

std::optional<std::vector<std::string>> Queue::cancel(const std::string& campaign) {
  auto db = db_.write();
  sql::Transaction t(*db);
  {
    auto q = db->prepare("SELECT cancelled FROM campaigns WHERE id = ?");
    q.bind_all(campaign);
    if (!q.step()) return std::nullopt;
  }
  const double now = now_seconds();
  // A campaign still piloting (fidelity mode auto) has no jobs: its pilot studies are what runs.
  std::vector<std::string> targets;
  {
    auto q = db->prepare("SELECT p.study FROM pilots p JOIN campaigns c ON c.id = p.campaign "
                         "WHERE p.campaign = ? AND c.fidelity IS NULL AND c.cancelled = 0");
    q.bind_all(campaign);
    while (q.step()) targets.push_back(q.text(0));
  }
  const bool piloting = !targets.empty();
  if (piloting) {
    // A pilot study another live campaign still waits on goes on for it.
    std::vector<std::string> own;
    for (const std::string& study : targets) {
      auto q = db->prepare("SELECT count(*) FROM pilots p JOIN campaigns c ON c.id = p.campaign "
                           "WHERE p.study = ? AND p.campaign != ? AND c.cancelled = 0 AND c.fidelity IS NULL");
      q.bind_all(study, campaign);
      q.step();
      if (q.integer(0) == 0) own.push_back(study);
    }
    targets = own;
  } else {
    // A campaign with nothing left to run stays as it is (completed).
    auto q = db->prepare("SELECT count(*) FROM jobs WHERE campaign = ? AND state IN (?, ?)");
    q.bind_all(campaign, name(JobState::queued), name(JobState::running));
    q.step();
    if (q.integer(0) == 0) {
      t.commit();
      return std::vector<std::string>{};
    }
  }
  db->prepare("UPDATE campaigns SET cancelled = 1, updated = ? WHERE id = ?").bind_all(now, campaign).run();
  if (!piloting) targets = {campaign};
  std::vector<std::string> running;
  for (const std::string& id : targets) {
    if (id != campaign)
      db->prepare("UPDATE campaigns SET cancelled = 1, updated = ? WHERE id = ?").bind_all(now, id).run();
    db->prepare("UPDATE jobs SET state = ?, finished_at = ?, error_code = ?, error_message = ? "
                "WHERE campaign = ? AND state = ?")
        .bind_all(name(JobState::cancelled), now, kCancelledCode,
                  id == campaign ? "campaign cancelled before the job started"
                                 : "campaign " + campaign + " cancelled while its pilot study ran",
                  id, name(JobState::queued))
        .run();
    auto q = db->prepare("SELECT id FROM jobs WHERE campaign = ? AND state = ?");
    q.bind_all(id, name(JobState::running));
    while (q.step()) running.push_back(q.text(0));
  }
  t.commit();
  return running;
}

int Queue::recover(bool adopt_batch) {
  auto db = db_.write();
  sql::Transaction t(*db);
  const double now = now_seconds();
  struct Row {
    std::string id;
    int attempts;
    double started;
    std::optional<std::string> worker;
    bool cancelled;
  };
  std::vector<Row> rows;
  {
    auto q = db->prepare("SELECT j.id, j.attempts, j.started_at, j.worker, c.cancelled FROM jobs j "
                         "JOIN campaigns c ON c.id = j.campaign WHERE j.state = ? AND NOT (? AND EXISTS "
                         "(SELECT 1 FROM batch_tasks b WHERE b.job = j.id AND b.attempt = j.attempts))");
    q.bind_all(name(JobState::running), adopt_batch ? 1 : 0);
    while (q.step())
      rows.push_back({q.text(0), int(q.integer(1)), q.real(2), q.optional_text(3), q.integer(4) != 0});
  }
  for (const Row& r : rows) {
    log_attempt(*db, r.id, r.attempts, r.started, now, r.worker, Outcome::interrupted, kInterruptedByRestart,
                "the daemon stopped while the job ran");
    if (r.cancelled)
      db->prepare("UPDATE jobs SET state = ?, finished_at = ?, worker = NULL WHERE id = ?")
          .bind_all(name(JobState::cancelled), now, r.id)
          .run();
    else
      requeue_uncounted(*db, r.id);
  }
  t.commit();
  return int(rows.size());
}

std::optional<Claim> Queue::claim(const std::string& worker, const std::string& held_sample,
                                  const std::set<std::string>& busy, double now,
                                  const std::set<std::string>& preparing) {
  const auto list = [](const std::set<std::string>& keys) {
    json out = json::array();
    for (const std::string& k : keys) out.push_back(k);
    return out.dump();
  };
  auto db = db_.write();
  sql::Transaction t(*db);
  Claim c;
  {
    auto q = db->prepare(
        "SELECT id, campaign, sample, attempts, scene FROM jobs WHERE state = ? AND not_before <= ? "
        "AND NOT (sample IN (SELECT value FROM json_each(?)) "
        "         AND NOT EXISTS (SELECT 1 FROM samples s WHERE s.key = jobs.sample AND s.runs > 0)) "
        "ORDER BY (sample IN (SELECT value FROM json_each(?))) ASC, campaign_seq, rank, (sample = ?) DESC, "
        "case_idx, location LIMIT 1");
    q.bind_all(name(JobState::queued), now, list(preparing), list(busy), held_sample);
    if (!q.step()) return std::nullopt;
    c.job = q.text(0);
    c.campaign = q.text(1);
    c.sample = q.text(2);
    c.attempt = int(q.integer(3)) + 1;
    c.scene = json::parse(q.text(4));
  }
  db->prepare("UPDATE jobs SET state = ?, attempts = ?, started_at = ?, worker = ? WHERE id = ?")
      .bind_all(name(JobState::running), c.attempt, now, worker, c.job)
      .run();
  t.commit();
  return c;
}

bool Queue::complete(const std::string& job, int attempt, const json& metrics, const json& run,
                     const json& series, double now, const json& analysis) {
  const std::string series_blob = deflate_text(dump(series));
  const std::optional<sql::Blob> analysis_blob =
      analysis.is_null() ? std::nullopt : std::optional<sql::Blob>(sql::Blob{deflate_text(dump(analysis))});
  const double wall = run.value("wall", 0.0);
  // An impact's run says its grains and steps; a triaxial test's its particle_steps
  // (common/triaxial.h).
  const double steps = run.contains("grains")
                           ? double(run.value("steps", std::int64_t(0))) * double(run.value("grains", std::int64_t(0)))
                           : run.value("particle_steps", 0.0);
  auto db = db_.write();
  sql::Transaction t(*db);
  const auto a = running_attempt(*db, job, attempt);
  if (!a) return false;
  db->prepare("UPDATE jobs SET state = ?, finished_at = ?, wall = ?, particle_steps = ? WHERE id = ?")
      .bind_all(name(JobState::done), now, wall, steps, job)
      .run();
  db->prepare("INSERT INTO results(job, metrics, run, series, created, analysis) VALUES (?,?,?,?,?,?)")
      .bind_all(job, dump(metrics), dump(run), sql::Blob{series_blob}, now, analysis_blob)
      .run();
  log_attempt(*db, job, attempt, a->started, now, a->worker, Outcome::done, "", "");
  const json info = run.contains("sample") ? run["sample"] : json(nullptr);
  const bool rebuilt = info.is_object() && info.contains(protocol::kRejectedCacheFile);
  db->prepare("UPDATE samples SET runs = runs + 1, first_used = coalesce(first_used, ?), last_used = ?, "
              "info = coalesce(?, info), rebuilt = rebuilt + ? WHERE key = ?")
      .bind_all(now, now, info.is_null() ? std::optional<std::string>() : info.dump(), int(rebuilt), a->sample)
      .run();
  stop_when_decided(*db, a->campaign, job, now);
  touch_campaign(*db, a->campaign, now);
  t.commit();
  return true;
}

bool Queue::fail(const std::string& job, int attempt, const std::string& code, const std::string& message,
                 std::optional<double> retry_at, double now) {
  auto db = db_.write();
  sql::Transaction t(*db);
  const auto a = running_attempt(*db, job, attempt);
  if (!a) return false;
  Outcome outcome;
  if (a->cancelled) {
    outcome = Outcome::cancelled;
    const bool asked = code == kCancelledCode;  // the worker answered the cancel
    db->prepare("UPDATE jobs SET state = ?, finished_at = ?, error_code = ?, error_message = ? WHERE id = ?")
        .bind_all(name(JobState::cancelled), now, kCancelledCode,
                  asked ? message : "campaign cancelled (" + code + ": " + message + ")", job)
        .run();
  } else if (retry_at) {
    outcome = Outcome::retry;
    db->prepare("UPDATE jobs SET state = ?, not_before = ?, error_code = ?, error_message = ?, "
                "worker = NULL WHERE id = ?")
        .bind_all(name(JobState::queued), *retry_at, code, message, job)
        .run();
  } else {
    outcome = Outcome::failed;
    db->prepare("UPDATE jobs SET state = ?, finished_at = ?, error_code = ?, error_message = ? WHERE id = ?")
        .bind_all(name(JobState::failed), now, code, message, job)
        .run();
    stop_when_decided(*db, a->campaign, job, now);  // one location fewer to come may settle its case
  }
  log_attempt(*db, job, attempt, a->started, now, a->worker, outcome, code, message);
  touch_campaign(*db, a->campaign, now);
  t.commit();
  return true;
}

bool Queue::requeue(const std::string& job, int attempt, const std::string& why, double now) {
  auto db = db_.write();
  sql::Transaction t(*db);
  const auto a = running_attempt(*db, job, attempt);
  if (!a) return false;
  if (a->cancelled)
    db->prepare("UPDATE jobs SET state = ?, finished_at = ? WHERE id = ?")
        .bind_all(name(JobState::cancelled), now, job)
        .run();
  else
    requeue_uncounted(*db, job);
  log_attempt(*db, job, attempt, a->started, now, a->worker, Outcome::interrupted, kInterruptedByShutdown, why);
  t.commit();
  return true;
}

}  // namespace talus::orch
