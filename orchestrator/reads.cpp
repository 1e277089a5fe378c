// The store's queries (reads.h). State names are bound from job_state.h, never spelled in SQL.
#include "reads.h"

#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "common/bouncing.h"
#include "compression.h"
#include "database.h"

namespace talus::orch {

using sql::Statement;

namespace {

const char* const kJobColumns =
    "j.id, j.campaign, j.case_idx, j.location, j.x, j.y, j.sample, j.state, j.attempts, j.queued_at, "
    "j.started_at, j.finished_at, j.not_before, j.worker, j.error_code, j.error_message, j.wall, "
    "j.particle_steps, ";  // then kBatchTaskColumns, from kJobFrom's join
constexpr int kBatchColumn = 18;
constexpr int kAfterJobColumns = kBatchColumn + kBatchTaskColumnCount;  // the first column after them
// The FROM of kJobColumns: the job and the batch task of its current attempt.
const char* const kJobFrom = " FROM jobs j LEFT JOIN batch_tasks b ON b.job = j.id AND b.attempt = j.attempts";

JobRow read_job(const Statement& s) {
  JobRow j;
  j.id = s.text(0);
  j.campaign = s.text(1);
  j.case_index = int(s.integer(2));
  j.location = int(s.integer(3));
  j.x = s.real(4);
  j.y = s.real(5);
  j.sample = s.text(6);
  j.state = parse_state(s.text(7)).value_or(JobState::queued);
  j.attempts = int(s.integer(8));
  j.queued_at = s.real(9);
  j.started_at = s.real(10);
  j.finished_at = s.real(11);
  j.not_before = s.real(12);
  j.worker = s.optional_text(13);
  j.error_code = s.optional_text(14);
  j.error_message = s.optional_text(15);
  j.wall = s.real(16);
  j.particle_steps = s.real(17);
  // A job requeued since (worker NULL) shows no task: the row found is an earlier attempt's.
  if (j.worker && !s.is_null(kBatchColumn)) j.batch = read_batch_task(s, kBatchColumn);
  return j;
}

// The metrics and run columns that follow kJobColumns, when the job has a result.
void read_result(const Statement& s, JobRow& j) {
  if (s.is_null(kAfterJobColumns)) return;
  j.metrics = json::parse(s.text(kAfterJobColumns));
  j.run = json::parse(s.text(kAfterJobColumns + 1));
}

const char* const kCampaignColumns =
    "c.id, c.seq, c.name, c.hash, c.cancelled, c.created, c.updated, c.spec, c.normalized, c.n_cases, "
    "c.n_locations, c.kind, c.fidelity, "
    "(SELECT group_concat(study, ' ') FROM (SELECT p.study FROM pilots p JOIN campaigns s ON s.id = p.study "
    "WHERE p.campaign = c.id ORDER BY s.seq))";

CampaignRow read_campaign(const Statement& s) {
  CampaignRow c;
  c.id = s.text(0);
  c.seq = s.integer(1);
  c.name = s.text(2);
  c.hash = s.text(3);
  c.cancelled = s.integer(4) != 0;
  c.created = s.real(5);
  c.updated = s.real(6);
  c.spec = s.text(7);
  c.normalized = json::parse(s.text(8));
  c.cases = s.integer(9);
  c.locations = s.integer(10);
  c.kind = s.text(11);
  if (!s.is_null(12)) c.fidelity = json::parse(s.text(12));
  if (!s.is_null(13)) {
    std::istringstream ids(s.text(13));
    for (std::string id; ids >> id;) c.pilots.push_back(id);
  }
  c.done_wall = c.done_particle_steps = 0;
  c.first_started = c.last_finished = std::numeric_limits<double>::quiet_NaN();
  return c;
}

// Job counts, done wall time and particle-steps, first start and last finish: one grouped
// scan of the jobs (of one campaign, or of all).
void add_counts(sql::Connection& db, std::vector<CampaignRow>& rows, const std::string* only) {
  std::string q =
      "SELECT campaign, state, count(*), total(wall), total(particle_steps), min(started_at), max(finished_at) "
      "FROM jobs";
  if (only) q += " WHERE campaign = ?";
  q += " GROUP BY campaign, state";
  auto st = db.prepare(q);
  if (only) st.bind(1, *only);
  std::map<std::string, CampaignRow*> by_id;
  for (CampaignRow& r : rows) by_id[r.id] = &r;
  while (st.step()) {
    auto it = by_id.find(st.text(0));
    if (it == by_id.end()) continue;
    CampaignRow& c = *it->second;
    const auto state = parse_state(st.text(1));
    if (!state) continue;
    c.counts[*state] = st.integer(2);
    if (*state == JobState::done) {
      c.done_wall = st.real(3);
      c.done_particle_steps = st.real(4);
      c.last_finished = st.real(6);
    }
    const double started = st.real(5);
    if (std::isfinite(started) && !(c.first_started <= started)) c.first_started = started;
  }
}

const char* const kSampleColumns =
    "s.key, s.dimension, s.thickness_rm, s.medium, s.info, s.first_used, s.last_used, s.runs, "
    "(SELECT count(*) FROM jobs j WHERE j.sample = s.key)";

SampleRow read_sample(const Statement& s) {
  SampleRow r;
  r.key = s.text(0);
  r.dimension = int(s.integer(1));
  r.thickness_rm = s.real(2);
  r.medium = json::parse(s.text(3));
  r.info = s.is_null(4) ? json(nullptr) : json::parse(s.text(4));
  r.first_used = s.real(5);
  r.last_used = s.real(6);
  r.runs = s.integer(7);
  r.jobs = s.integer(8);
  return r;
}

// The fields of a done job the cost model reads: "object.field" of its scene, "field" of its
// result's run.
const char* const kSceneFields[] = {"kind",
                                    "dimension",
                                    "medium.length",
                                    "medium.width",
                                    "medium.thickness_rm",
                                    "medium.mean_radius",
                                    "medium.radius_spread",
                                    "medium.density",
                                    "contact.normal_modulus",
                                    "contact.stiffness_ratio",
                                    "contact.rolling_stiffness",
                                    "boulder.radius_rm",
                                    "boulder.density",
                                    "run.duration",
                                    "fidelity.time_step_factor",
                                    "fidelity.early_stop",
                                    "fidelity.domain",
                                    "triaxial.grains",
                                    "triaxial.strain_rate",
                                    "triaxial.max_axial_strain"};
const char* const kRunFields[] = {"dt", "steps", "grains", "simulated", "wall", "particle_steps", "sample.reused"};
// ... and of its metrics, the local verdict's inputs (common/bouncing.h).
const char* const kVerdictFields[] = {"t_prime", "window_forces", "weight"};

// SQL that rebuilds the JSON text in `column` with only these fields (nested as they were), so
// SQLite does the reading of the large stored documents and C++ parses a few numbers.
template <std::size_t N>
std::string json_subset(const std::string& column, const char* const (&fields)[N]) {
  std::map<std::string, std::vector<std::string>> nested;  // object -> its fields
  std::string top;
  auto extract = [&](const std::string& path) { return "json_extract(" + column + ", '$." + path + "')"; };
  for (const char* f : fields) {
    const std::string path = f;
    const auto dot = path.find('.');
    if (dot == std::string::npos) {
      top += (top.empty() ? "" : ", ") + ("'" + path + "', ") + extract(path);
    } else {
      nested[path.substr(0, dot)].push_back(path.substr(dot + 1));
    }
  }
  for (const auto& [object, names] : nested) {
    std::string inner;
    for (const std::string& n : names)
      inner += (inner.empty() ? "" : ", ") + ("'" + n + "', ") + extract(object + "." + n);
    top += (top.empty() ? "" : ", ") + ("'" + object + "', json_object(") + inner + ")";
  }
  return "json_object(" + top + ")";
}

}  // namespace

std::optional<CampaignRow> Reads::campaign(const std::string& id) {
  auto db = db_.read();
  sql::Transaction t(*db, false);  // one snapshot for all the counts
  auto q = db->prepare(std::string("SELECT ") + kCampaignColumns + " FROM campaigns c WHERE c.id = ?");
  q.bind_all(id);
  if (!q.step()) return std::nullopt;
  std::vector<CampaignRow> rows = {read_campaign(q)};
  add_counts(*db, rows, &id);
  return rows.front();
}

std::vector<CampaignRow> Reads::campaigns(std::initializer_list<const char*> kinds) {
  json names = json::array();
  for (const char* k : kinds) names.push_back(k);
  auto db = db_.read();
  sql::Transaction t(*db, false);
  auto q = db->prepare(std::string("SELECT ") + kCampaignColumns +
                       " FROM campaigns c WHERE c.kind IN (SELECT value FROM json_each(?)) ORDER BY c.seq");
  q.bind_all(names.dump());
  std::vector<CampaignRow> out;
  while (q.step()) out.push_back(read_campaign(q));
  add_counts(*db, out, nullptr);
  return out;
}

std::vector<StudyRun> Reads::study_runs(const std::string& study) {
  auto db = db_.read();
  sql::Transaction t(*db, false);
  auto q = db->prepare(
      "SELECT s.scene_hash, s.job, j.campaign, j.state, j.error_code, j.error_message, r.metrics, r.run "
      "FROM study_runs s JOIN jobs j ON j.id = s.job LEFT JOIN results r ON r.job = j.id "
      "WHERE s.study = ? ORDER BY j.case_idx, s.scene_hash");
  q.bind_all(study);
  std::vector<StudyRun> out;
  while (q.step()) {
    StudyRun r;
    r.scene_hash = q.text(0);
    r.job = q.text(1);
    r.reused = q.text(2) != study;
    r.state = parse_state(q.text(3)).value_or(JobState::queued);
    r.error_code = q.optional_text(4);
    r.error_message = q.optional_text(5);
    if (!q.is_null(6)) {
      r.metrics = json::parse(q.text(6));
      r.run = json::parse(q.text(7));
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<JobRow> Reads::jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics) {
  auto db = db_.read();
  sql::Transaction t(*db, false);
  // The metrics alone: a campaign's views and its ETA read every done job's, the run info is
  // job()'s (parsing it too doubled the cost of each poll of a campaign of thousands of jobs).
  const std::string sql = std::string("SELECT ") + kJobColumns + kBatchTaskColumns +
                          (with_metrics ? std::string(", r.metrics") + kJobFrom + " LEFT JOIN results r ON r.job = j.id"
                                        : std::string(kJobFrom)) +
                          " WHERE j.campaign = ?" + (case_index ? " AND j.case_idx = ?" : "") +
                          " ORDER BY j.case_idx, j.location";
  auto q = db->prepare(sql);
  q.bind(1, campaign);
  if (case_index) q.bind(2, *case_index);
  std::vector<JobRow> out;
  while (q.step()) {
    JobRow j = read_job(q);
    if (with_metrics && !q.is_null(kAfterJobColumns)) j.metrics = json::parse(q.text(kAfterJobColumns));
    out.push_back(std::move(j));
  }
  return out;
}

std::optional<JobRow> Reads::job(const std::string& id) {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kJobColumns + kBatchTaskColumns + ", r.metrics, r.run, j.scene" +
                       kJobFrom + " LEFT JOIN results r ON r.job = j.id WHERE j.id = ?");
  q.bind_all(id);
  if (!q.step()) return std::nullopt;
  JobRow j = read_job(q);
  read_result(q, j);
  j.scene = json::parse(q.text(kAfterJobColumns + 2));
  return j;
}

std::vector<Attempt> Reads::attempts(const std::string& job) {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT a.attempt, a.started, a.finished, a.worker, a.outcome, a.code, a.message, ") +
                       kBatchTaskColumns +
                       " FROM attempts a LEFT JOIN batch_tasks b ON b.job = a.job AND b.attempt = a.attempt "
                       "WHERE a.job = ? ORDER BY a.rowid");
  q.bind_all(job);
  std::vector<Attempt> out;
  while (q.step()) {
    out.push_back({int(q.integer(0)), q.real(1), q.real(2), q.text(3), q.text(4), q.text(5), q.text(6), std::nullopt});
    if (!q.is_null(7)) out.back().batch = read_batch_task(q, 7);
  }
  return out;
}

std::optional<json> Reads::series(const std::string& job) {
  auto db = db_.read();
  auto q = db->prepare("SELECT series FROM results WHERE job = ?");
  q.bind_all(job);
  if (!q.step()) return std::nullopt;
  return json::parse(inflate_text(q.blob(0)));
}

std::optional<json> Reads::analysis(const std::string& job) {
  auto db = db_.read();
  auto q = db->prepare("SELECT analysis FROM results WHERE job = ?");
  q.bind_all(job);
  if (!q.step()) return std::nullopt;
  if (q.is_null(0)) return json(nullptr);
  return json::parse(inflate_text(q.blob(0)));
}

std::vector<CaseSpec> Reads::cases(const std::string& campaign) {
  auto db = db_.read();
  auto q = db->prepare("SELECT idx, radius_rm, thickness_rm, sample FROM cases WHERE campaign = ? ORDER BY idx");
  q.bind_all(campaign);
  std::vector<CaseSpec> out;
  while (q.step()) out.push_back({int(q.integer(0)), q.real(1), q.real(2), q.text(3)});
  return out;
}

std::optional<SampleRow> Reads::sample(const std::string& key) {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kSampleColumns + " FROM samples s WHERE s.key = ?");
  q.bind_all(key);
  if (!q.step()) return std::nullopt;
  return read_sample(q);
}

std::vector<SampleRow> Reads::samples() {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kSampleColumns + " FROM samples s ORDER BY s.rowid");
  std::vector<SampleRow> out;
  while (q.step()) out.push_back(read_sample(q));
  return out;
}

StoreStats Reads::stats() {
  auto db = db_.read();
  sql::Transaction t(*db, false);
  StoreStats s;
  auto q = db->prepare("SELECT state, count(*), total(particle_steps) FROM jobs GROUP BY state");
  while (q.step()) {
    const auto st = parse_state(q.text(0));
    if (!st) continue;
    s.jobs[*st] = q.integer(1);
    if (*st == JobState::done) s.particle_steps = q.real(2);
  }
  auto c = db->prepare("SELECT (SELECT count(*) FROM campaigns WHERE kind IN (?, ?)), (SELECT count(*) FROM results), "
                       "(SELECT total(rebuilt) FROM samples)");
  c.bind_all(kKindCampaign, kKindCalibration);
  c.step();
  s.campaigns = c.integer(0);
  s.results = c.integer(1);
  s.samples_rebuilt = std::int64_t(c.real(2));
  return s;
}

double Reads::recent_mean_wall(int n) {
  auto db = db_.read();
  auto q = db->prepare("SELECT avg(wall) FROM (SELECT wall FROM jobs WHERE state = ? AND wall IS NOT NULL "
                       "ORDER BY finished_at DESC LIMIT ?)");
  q.bind_all(state_name(JobState::done), n);
  q.step();
  return q.real(0);
}

std::vector<DoneRun> Reads::done_runs(const std::string& campaign, int recent) {
  // With the inputs of its local verdict, in an impact campaign only (a pilot's or a
  // calibration's runs are no cell of a diagram).
  static const std::string fields_sql =
      "SELECT " + json_subset("j.scene", kSceneFields) + ", " + json_subset("r.run", kRunFields) + ", " +
      "CASE WHEN c.kind = '" + std::string(kKindCampaign) + "' THEN " + json_subset("r.metrics", kVerdictFields) +
      " END, json_extract(c.normalized, '$.criteria.alpha_cri')"
      " FROM jobs j JOIN results r ON r.job = j.id JOIN campaigns c ON c.id = j.campaign WHERE j.id = ?";
  auto db = db_.read();
  sql::Transaction t(*db, false);  // the jobs and their results from one snapshot
  auto q = db->prepare(
      "SELECT j.id, j.campaign, j.case_idx, j.sample, j.finished_at - j.started_at, "
      "lead(j.started_at) OVER (PARTITION BY j.worker ORDER BY j.started_at) - j.finished_at FROM jobs j "
      "WHERE j.state = ?1 AND (j.campaign = ?2 OR j.id IN "
      "(SELECT id FROM jobs WHERE state = ?1 ORDER BY finished_at DESC LIMIT ?3)) ORDER BY j.finished_at");
  q.bind_all(state_name(JobState::done), campaign, recent);
  auto fields = db->prepare(fields_sql);
  std::lock_guard<std::mutex> lock(memo_mutex_);
  if (done_memo_.size() > kDoneMemo) done_memo_.clear();
  std::vector<DoneRun> out;
  while (q.step()) {
    const std::string id = q.text(0);
    auto m = done_memo_.find(id);
    if (m == done_memo_.end()) {
      fields.reset();
      fields.bind_all(id);
      if (!fields.step()) continue;  // done without a result: not possible (queue.h), skipped
      DoneFields f{fields.text(0), fields.text(1), std::nullopt};
      if (!fields.is_null(2) && !fields.is_null(3))
        f.bounced = common::local_bounce(json::parse(fields.text(2)), fields.real(3));
      m = done_memo_.emplace(id, std::move(f)).first;
    }
    out.push_back({id, q.text(1), q.text(3), int(q.integer(2)), q.real(4),
                   q.is_null(5) ? std::numeric_limits<double>::quiet_NaN() : q.real(5), json::parse(m->second.scene),
                   json::parse(m->second.run), m->second.bounced});
  }
  return out;
}

std::vector<std::string> Reads::pilots_over() {
  auto db = db_.read();
  auto q = db->prepare(
      "SELECT c.id FROM campaigns c WHERE c.cancelled = 0 AND c.fidelity IS NULL "
      "AND EXISTS (SELECT 1 FROM pilots p WHERE p.campaign = c.id) "
      "AND NOT EXISTS (SELECT 1 FROM pilots p JOIN study_runs r ON r.study = p.study JOIN jobs j ON j.id = r.job "
      "WHERE p.campaign = c.id AND j.state IN (?, ?)) ORDER BY c.seq");
  q.bind_all(state_name(JobState::queued), state_name(JobState::running));
  std::vector<std::string> out;
  while (q.step()) out.push_back(q.text(0));
  return out;
}

double Reads::next_ready() {
  auto db = db_.read();
  auto q = db->prepare("SELECT min(not_before) FROM jobs WHERE state = ?");
  q.bind_all(state_name(JobState::queued));
  q.step();
  return q.real(0);
}

}  // namespace talus::orch
