#include "store.h"

#include <zlib.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "sqlite.h"

namespace talus::orch {

using sql::Statement;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string CampaignRow::state() const {
  if (cancelled) return "cancelled";
  if (counts.queued + counts.running == 0) return "completed";
  if (counts.running > 0 || counts.done + counts.failed > 0) return "running";
  return "queued";
}

std::string deflate_text(const std::string& text) {
  uLongf size = compressBound(uLong(text.size()));
  std::string out(size + 8, '\0');
  // 8 bytes of little-endian original length, then the zlib stream.
  const std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) out[std::size_t(i)] = char((n >> (8 * i)) & 0xff);
  if (compress2(reinterpret_cast<Bytef*>(out.data() + 8), &size,
                reinterpret_cast<const Bytef*>(text.data()), uLong(text.size()), 6) != Z_OK)
    throw std::runtime_error("zlib: compress failed");
  out.resize(size + 8);
  return out;
}

std::string inflate_text(const std::string& bytes) {
  if (bytes.size() < 8) throw std::runtime_error("zlib: truncated");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[std::size_t(i)])) << (8 * i);
  if (n > (1ull << 32)) throw std::runtime_error("zlib: implausible size");
  std::string out(n, '\0');
  uLongf size = uLongf(n);
  if (uncompress(reinterpret_cast<Bytef*>(out.data()), &size,
                 reinterpret_cast<const Bytef*>(bytes.data() + 8), uLong(bytes.size() - 8)) != Z_OK ||
      size != n)
    throw std::runtime_error("zlib: corrupt data");
  return out;
}

namespace {

constexpr int kBusyTimeoutMs = 10000;
constexpr int kSchemaVersion = 1;

const char* const kSchemaSql = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS campaigns (
  seq        INTEGER PRIMARY KEY AUTOINCREMENT,
  id         TEXT NOT NULL UNIQUE,
  name       TEXT NOT NULL,
  hash       TEXT NOT NULL,
  cancelled  INTEGER NOT NULL DEFAULT 0,
  created    REAL NOT NULL,
  updated    REAL NOT NULL,
  spec       TEXT NOT NULL,
  normalized TEXT NOT NULL,
  n_cases    INTEGER NOT NULL,
  n_locations INTEGER NOT NULL
);
-- One live campaign per content: a resubmitted identical spec returns the existing one.
CREATE UNIQUE INDEX IF NOT EXISTS campaigns_live_hash ON campaigns(hash) WHERE cancelled = 0;
CREATE TABLE IF NOT EXISTS cases (
  campaign     TEXT NOT NULL REFERENCES campaigns(id),
  idx          INTEGER NOT NULL,
  radius_rm    REAL NOT NULL,
  thickness_rm REAL NOT NULL,
  sample       TEXT NOT NULL,
  PRIMARY KEY (campaign, idx)
);
CREATE TABLE IF NOT EXISTS jobs (
  id            TEXT PRIMARY KEY,
  campaign      TEXT NOT NULL REFERENCES campaigns(id),
  campaign_seq  INTEGER NOT NULL,
  case_idx      INTEGER NOT NULL,
  location      INTEGER NOT NULL,
  x             REAL NOT NULL,
  y             REAL NOT NULL,
  sample        TEXT NOT NULL,
  scene         TEXT NOT NULL,
  state         TEXT NOT NULL CHECK (state IN ('queued','running','done','failed','cancelled')),
  attempts      INTEGER NOT NULL DEFAULT 0,
  not_before    REAL NOT NULL DEFAULT 0,
  queued_at     REAL NOT NULL,
  started_at    REAL,
  finished_at   REAL,
  worker        TEXT,
  error_code    TEXT,
  error_message TEXT,
  wall          REAL,
  particle_steps REAL
);
CREATE INDEX IF NOT EXISTS jobs_campaign ON jobs(campaign, case_idx, location);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, not_before);
CREATE INDEX IF NOT EXISTS jobs_campaign_state ON jobs(campaign, state);
CREATE TABLE IF NOT EXISTS results (
  job     TEXT PRIMARY KEY REFERENCES jobs(id),
  metrics TEXT NOT NULL,
  run     TEXT NOT NULL,
  series  BLOB NOT NULL,
  created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS attempts (
  job      TEXT NOT NULL REFERENCES jobs(id),
  attempt  INTEGER NOT NULL,
  started  REAL,
  finished REAL NOT NULL,
  worker   TEXT,
  outcome  TEXT NOT NULL,
  code     TEXT,
  message  TEXT
);
CREATE INDEX IF NOT EXISTS attempts_job ON attempts(job);
CREATE TABLE IF NOT EXISTS samples (
  key          TEXT PRIMARY KEY,
  dimension    INTEGER NOT NULL,
  thickness_rm REAL NOT NULL,
  medium       TEXT NOT NULL,
  info         TEXT,
  first_used   REAL,
  last_used    REAL,
  runs         INTEGER NOT NULL DEFAULT 0
);
)sql";

const char* const kJobColumns =
    "j.id, j.campaign, j.case_idx, j.location, j.x, j.y, j.sample, j.state, j.attempts, j.queued_at, "
    "j.started_at, j.finished_at, j.not_before, j.worker, j.error_code, j.error_message, j.wall, "
    "j.particle_steps";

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
  return j;
}

const char* const kCampaignColumns =
    "c.id, c.seq, c.name, c.hash, c.cancelled, c.created, c.updated, c.spec, c.normalized, c.n_cases, "
    "c.n_locations";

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
    const std::int64_t n = st.integer(2);
    c.counts[*state] = n;
    if (*state == JobState::done) {
      c.done_wall = st.real(3);
      c.done_particle_steps = st.real(4);
      c.last_finished = st.real(6);
    }
    const double started = st.real(5);
    if (std::isfinite(started) && !(c.first_started <= started)) c.first_started = started;
  }
}

void log_attempt(sql::Connection& db, const std::string& job, int attempt, double started, double now,
                 const std::optional<std::string>& worker, const std::string& outcome,
                 const std::string& code, const std::string& message) {
  db.prepare("INSERT INTO attempts(job, attempt, started, finished, worker, outcome, code, message) "
             "VALUES (?,?,?,?,?,?,?,?)")
      .bind_all(job, attempt, started, now, worker, outcome, code, message)
      .run();
}

}  // namespace

class Store::ReadLease {
 public:
  explicit ReadLease(Store& s) : s_(s), c_(s.acquire()) {}
  ~ReadLease() { s_.release(c_); }
  sql::Connection& operator*() { return c_; }
  sql::Connection* operator->() { return &c_; }

 private:
  Store& s_;
  sql::Connection& c_;
};

Store::Store(const std::string& path, int read_connections) : path_(path) {
  writer_ = std::make_unique<sql::Connection>(path, true, kBusyTimeoutMs);
  {
    sql::Transaction t(*writer_);
    writer_->exec(kSchemaSql);
    auto q = writer_->prepare("SELECT value FROM meta WHERE key = 'schema_version'");
    if (q.step()) {
      if (std::stoi(q.text(0)) != kSchemaVersion)
        throw std::runtime_error(path + ": store schema version " + q.text(0) + ", this talusd knows " +
                                 std::to_string(kSchemaVersion));
    } else {
      writer_->prepare("INSERT INTO meta(key, value) VALUES ('schema_version', ?)")
          .bind_all(std::to_string(kSchemaVersion))
          .run();
    }
    t.commit();
  }
  for (int i = 0; i < std::max(1, read_connections); ++i) {
    readers_.push_back(std::make_unique<sql::Connection>(path, false, kBusyTimeoutMs));
    readers_.back()->exec("PRAGMA query_only=ON");
    idle_.push_back(readers_.back().get());
  }
}

Store::~Store() = default;

sql::Connection& Store::acquire() {
  std::unique_lock<std::mutex> lock(pool_mutex_);
  pool_cv_.wait(lock, [&] { return !idle_.empty(); });
  sql::Connection* c = idle_.back();
  idle_.pop_back();
  return *c;
}

void Store::release(sql::Connection& c) {
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    idle_.push_back(&c);
  }
  pool_cv_.notify_one();
}

// --- writes ------------------------------------------------------------------------------------

Submitted Store::submit(const std::string& verbatim, const Plan& plan) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  Submitted out;
  {
    auto q = db.prepare("SELECT id FROM campaigns WHERE hash = ? AND cancelled = 0");
    q.bind_all(plan.hash);
    if (q.step()) {
      out.id = q.text(0);
      out.created = false;
    }
  }
  if (out.id.empty()) {
    const double now = now_seconds();
    std::int64_t seq;
    {
      auto q = db.prepare("SELECT coalesce(max(seq), 0) + 1 FROM campaigns");
      q.step();
      seq = q.integer(0);
      // AUTOINCREMENT never reuses a seq, even of a deleted row; follow sqlite_sequence.
      auto s = db.prepare("SELECT seq + 1 FROM sqlite_sequence WHERE name = 'campaigns'");
      if (s.step()) seq = std::max(seq, s.integer(0));
    }
    out.id = "c" + std::to_string(seq);
    out.created = true;
    db.prepare("INSERT INTO campaigns(seq, id, name, hash, cancelled, created, updated, spec, normalized, "
               "n_cases, n_locations) VALUES (?,?,?,?,0,?,?,?,?,?,?)")
        .bind_all(seq, out.id, plan.normalized.value("name", std::string()), plan.hash, now, now, verbatim,
                  plan.normalized.dump(), plan.cases.size(), plan.locations.size())
        .run();
    auto ins_case = db.prepare("INSERT INTO cases(campaign, idx, radius_rm, thickness_rm, sample) VALUES (?,?,?,?,?)");
    auto ins_job = db.prepare(
        "INSERT INTO jobs(id, campaign, campaign_seq, case_idx, location, x, y, sample, scene, state, "
        "queued_at) VALUES (?,?,?,?,?,?,?,?,?,'queued',?)");
    auto ins_sample = db.prepare(
        "INSERT INTO samples(key, dimension, thickness_rm, medium) VALUES (?,?,?,?) ON CONFLICT(key) DO NOTHING");
    for (const CaseSpec& c : plan.cases) {
      ins_case.bind_all(out.id, c.index, c.radius_rm, c.thickness_rm, c.sample).run();
      ins_case.reset();
      ins_sample.bind_all(c.sample, plan.dimension, c.thickness_rm, plan.normalized["medium"].dump()).run();
      ins_sample.reset();
      for (const LocationSpec& l : plan.locations) {
        const std::string id = out.id + "-" + std::to_string(c.index) + "-" + std::to_string(l.index);
        ins_job.bind_all(id, out.id, seq, c.index, l.index, l.x, l.y, c.sample, job_scene(plan, c, l).dump(), now)
            .run();
        ins_job.reset();
      }
    }
  }
  t.commit();
  return out;
}

std::optional<std::vector<std::string>> Store::cancel(const std::string& campaign) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  {
    auto q = db.prepare("SELECT cancelled FROM campaigns WHERE id = ?");
    q.bind_all(campaign);
    if (!q.step()) return std::nullopt;
  }
  const double now = now_seconds();
  {
    // A campaign with nothing left to run stays as it is (completed).
    auto q = db.prepare("SELECT count(*) FROM jobs WHERE campaign = ? AND state IN ('queued', 'running')");
    q.bind_all(campaign);
    q.step();
    if (q.integer(0) == 0) {
      t.commit();
      return std::vector<std::string>{};
    }
  }
  db.prepare("UPDATE campaigns SET cancelled = 1, updated = ? WHERE id = ?").bind_all(now, campaign).run();
  db.prepare("UPDATE jobs SET state = 'cancelled', finished_at = ?, error_code = 'cancelled', "
             "error_message = 'campaign cancelled before the job started' "
             "WHERE campaign = ? AND state = 'queued'")
      .bind_all(now, campaign)
      .run();
  std::vector<std::string> running;
  auto q = db.prepare("SELECT id FROM jobs WHERE campaign = ? AND state = 'running'");
  q.bind_all(campaign);
  while (q.step()) running.push_back(q.text(0));
  t.commit();
  return running;
}

int Store::recover() {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  const double now = now_seconds();
  int n = 0;
  {
    auto q = db.prepare("SELECT j.id, j.attempts, j.started_at, j.worker, c.cancelled FROM jobs j "
                        "JOIN campaigns c ON c.id = j.campaign WHERE j.state = 'running'");
    struct Row {
      std::string id;
      int attempts;
      double started;
      std::optional<std::string> worker;
      bool cancelled;
    };
    std::vector<Row> rows;
    while (q.step())
      rows.push_back({q.text(0), int(q.integer(1)), q.real(2), q.optional_text(3), q.integer(4) != 0});
    for (const Row& r : rows) {
      log_attempt(db, r.id, r.attempts, r.started, now, r.worker, "interrupted", "daemon_restart",
                  "the daemon stopped while the job ran");
      if (r.cancelled)
        db.prepare("UPDATE jobs SET state = 'cancelled', finished_at = ?, worker = NULL WHERE id = ?")
            .bind_all(now, r.id)
            .run();
      else
        db.prepare("UPDATE jobs SET state = 'queued', attempts = max(attempts - 1, 0), not_before = 0, "
                   "worker = NULL, started_at = NULL WHERE id = ?")
            .bind_all(r.id)
            .run();
      ++n;
    }
  }
  t.commit();
  return n;
}

std::optional<Claim> Store::claim(const std::string& worker, const std::string& held_sample,
                                  const std::set<std::string>& busy, double now) {
  json busy_list = json::array();
  for (const std::string& s : busy) busy_list.push_back(s);
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  Claim c;
  {
    auto q = db.prepare(
        "SELECT id, campaign, sample, attempts, scene FROM jobs WHERE state = 'queued' AND not_before <= ? "
        "ORDER BY (sample = ?) DESC, (sample IN (SELECT value FROM json_each(?))) ASC, "
        "campaign_seq, case_idx, location LIMIT 1");
    q.bind_all(now, held_sample, busy_list.dump());
    if (!q.step()) return std::nullopt;
    c.job = q.text(0);
    c.campaign = q.text(1);
    c.sample = q.text(2);
    c.attempt = int(q.integer(3)) + 1;
    c.scene = json::parse(q.text(4));
  }
  db.prepare("UPDATE jobs SET state = 'running', attempts = ?, started_at = ?, worker = ? WHERE id = ?")
      .bind_all(c.attempt, now, worker, c.job)
      .run();
  t.commit();
  return c;
}

bool Store::complete(const std::string& job, int attempt, const json& metrics, const json& run,
                     const json& series, double now) {
  const std::string series_blob = deflate_text(series.dump(-1, ' ', false, json::error_handler_t::replace));
  const double wall = run.value("wall", 0.0);
  const double steps = double(run.value("steps", std::int64_t(0))) * double(run.value("grains", std::int64_t(0)));
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  double started = std::numeric_limits<double>::quiet_NaN();
  std::optional<std::string> worker;
  std::string sample, campaign;
  {
    auto q = db.prepare("SELECT started_at, worker, sample, campaign FROM jobs WHERE id = ? AND state = 'running' AND attempts = ?");
    q.bind_all(job, attempt);
    if (!q.step()) return false;
    started = q.real(0);
    worker = q.optional_text(1);
    sample = q.text(2);
    campaign = q.text(3);
  }
  db.prepare("UPDATE jobs SET state = 'done', finished_at = ?, wall = ?, particle_steps = ? WHERE id = ?")
      .bind_all(now, wall, steps, job)
      .run();
  db.prepare("INSERT INTO results(job, metrics, run, series, created) VALUES (?,?,?,?,?)")
      .bind_all(job, metrics.dump(-1, ' ', false, json::error_handler_t::replace),
                run.dump(-1, ' ', false, json::error_handler_t::replace), sql::Blob{series_blob}, now)
      .run();
  log_attempt(db, job, attempt, started, now, worker, "done", "", "");
  const json info = run.contains("sample") ? run["sample"] : json(nullptr);
  db.prepare("UPDATE samples SET runs = runs + 1, first_used = coalesce(first_used, ?), last_used = ?, "
             "info = coalesce(?, info) WHERE key = ?")
      .bind_all(now, now, info.is_null() ? std::optional<std::string>() : info.dump(), sample)
      .run();
  db.prepare("UPDATE campaigns SET updated = ? WHERE id = ?").bind_all(now, campaign).run();
  t.commit();
  return true;
}

bool Store::fail(const std::string& job, int attempt, const std::string& code, const std::string& message,
                 std::optional<double> retry_at, double now) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  double started;
  std::optional<std::string> worker;
  bool cancelled;
  std::string campaign;
  {
    auto q = db.prepare("SELECT j.started_at, j.worker, c.cancelled, c.id FROM jobs j JOIN campaigns c ON c.id = j.campaign "
                        "WHERE j.id = ? AND j.state = 'running' AND j.attempts = ?");
    q.bind_all(job, attempt);
    if (!q.step()) return false;
    started = q.real(0);
    worker = q.optional_text(1);
    cancelled = q.integer(2) != 0;
    campaign = q.text(3);
  }
  std::string outcome;
  if (cancelled) {
    outcome = "cancelled";
    db.prepare("UPDATE jobs SET state = 'cancelled', finished_at = ?, error_code = ?, error_message = ? WHERE id = ?")
        .bind_all(now, code == "cancelled" ? code : "cancelled",
                  code == "cancelled" ? message : "campaign cancelled (" + code + ": " + message + ")", job)
        .run();
  } else if (retry_at) {
    outcome = "retry";
    db.prepare("UPDATE jobs SET state = 'queued', not_before = ?, error_code = ?, error_message = ?, "
               "worker = NULL WHERE id = ?")
        .bind_all(*retry_at, code, message, job)
        .run();
  } else {
    outcome = "failed";
    db.prepare("UPDATE jobs SET state = 'failed', finished_at = ?, error_code = ?, error_message = ? WHERE id = ?")
        .bind_all(now, code, message, job)
        .run();
  }
  log_attempt(db, job, attempt, started, now, worker, outcome, code, message);
  db.prepare("UPDATE campaigns SET updated = ? WHERE id = ?").bind_all(now, campaign).run();
  t.commit();
  return true;
}

bool Store::requeue(const std::string& job, int attempt, const std::string& why, double now) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  sql::Connection& db = *writer_;
  sql::Transaction t(db);
  double started;
  std::optional<std::string> worker;
  bool cancelled;
  {
    auto q = db.prepare("SELECT j.started_at, j.worker, c.cancelled FROM jobs j JOIN campaigns c ON c.id = j.campaign "
                        "WHERE j.id = ? AND j.state = 'running' AND j.attempts = ?");
    q.bind_all(job, attempt);
    if (!q.step()) return false;
    started = q.real(0);
    worker = q.optional_text(1);
    cancelled = q.integer(2) != 0;
  }
  if (cancelled)
    db.prepare("UPDATE jobs SET state = 'cancelled', finished_at = ? WHERE id = ?").bind_all(now, job).run();
  else
    db.prepare("UPDATE jobs SET state = 'queued', attempts = max(attempts - 1, 0), not_before = 0, worker = NULL, "
               "started_at = NULL WHERE id = ?")
        .bind_all(job)
        .run();
  log_attempt(db, job, attempt, started, now, worker, "interrupted", "shutdown", why);
  t.commit();
  return true;
}

// --- reads -------------------------------------------------------------------------------------

std::optional<CampaignRow> Store::campaign(const std::string& id) {
  ReadLease db(*this);
  sql::Transaction t(*db, false);  // one snapshot for all the counts
  auto q = db->prepare(std::string("SELECT ") + kCampaignColumns + " FROM campaigns c WHERE c.id = ?");
  q.bind_all(id);
  if (!q.step()) return std::nullopt;
  std::vector<CampaignRow> rows = {read_campaign(q)};
  add_counts(*db, rows, &id);
  return rows.front();
}

std::vector<CampaignRow> Store::campaigns() {
  ReadLease db(*this);
  sql::Transaction t(*db, false);
  auto q = db->prepare(std::string("SELECT ") + kCampaignColumns + " FROM campaigns c ORDER BY c.seq");
  std::vector<CampaignRow> out;
  while (q.step()) out.push_back(read_campaign(q));
  add_counts(*db, out, nullptr);
  return out;
}

std::vector<JobRow> Store::jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics) {
  ReadLease db(*this);
  sql::Transaction t(*db, false);
  std::string sql = std::string("SELECT ") + kJobColumns +
                    (with_metrics ? ", r.metrics, r.run FROM jobs j LEFT JOIN results r ON r.job = j.id"
                                  : " FROM jobs j") +
                    " WHERE j.campaign = ?" + (case_index ? " AND j.case_idx = ?" : "") +
                    " ORDER BY j.case_idx, j.location";
  auto q = db->prepare(sql);
  q.bind(1, campaign);
  if (case_index) q.bind(2, *case_index);
  std::vector<JobRow> out;
  while (q.step()) {
    JobRow j = read_job(q);
    if (with_metrics && !q.is_null(18)) {
      j.metrics = json::parse(q.text(18));
      j.run = json::parse(q.text(19));
    }
    out.push_back(std::move(j));
  }
  return out;
}

std::optional<JobRow> Store::job(const std::string& id) {
  ReadLease db(*this);
  auto q = db->prepare(std::string("SELECT ") + kJobColumns +
                       ", r.metrics, r.run, j.scene FROM jobs j LEFT JOIN results r ON r.job = j.id WHERE j.id = ?");
  q.bind_all(id);
  if (!q.step()) return std::nullopt;
  JobRow j = read_job(q);
  if (!q.is_null(18)) {
    j.metrics = json::parse(q.text(18));
    j.run = json::parse(q.text(19));
  }
  j.scene = json::parse(q.text(20));
  return j;
}

std::vector<Attempt> Store::attempts(const std::string& job) {
  ReadLease db(*this);
  auto q = db->prepare("SELECT attempt, started, finished, worker, outcome, code, message FROM attempts "
                       "WHERE job = ? ORDER BY rowid");
  q.bind_all(job);
  std::vector<Attempt> out;
  while (q.step())
    out.push_back({int(q.integer(0)), q.real(1), q.real(2), q.text(3), q.text(4), q.text(5), q.text(6)});
  return out;
}

std::optional<json> Store::series(const std::string& job) {
  ReadLease db(*this);
  auto q = db->prepare("SELECT series FROM results WHERE job = ?");
  q.bind_all(job);
  if (!q.step()) return std::nullopt;
  return json::parse(inflate_text(q.blob(0)));
}

std::vector<CaseSpec> Store::cases(const std::string& campaign) {
  ReadLease db(*this);
  auto q = db->prepare("SELECT idx, radius_rm, thickness_rm, sample FROM cases WHERE campaign = ? ORDER BY idx");
  q.bind_all(campaign);
  std::vector<CaseSpec> out;
  while (q.step()) out.push_back({int(q.integer(0)), q.real(1), q.real(2), q.text(3)});
  return out;
}

StoreStats Store::stats() {
  ReadLease db(*this);
  sql::Transaction t(*db, false);
  StoreStats s;
  auto q = db->prepare("SELECT state, count(*), total(particle_steps) FROM jobs GROUP BY state");
  while (q.step()) {
    const auto st = parse_state(q.text(0));
    if (!st) continue;
    const std::int64_t n = q.integer(1);
    s.jobs[*st] = n;
    if (*st == JobState::done) s.particle_steps = q.real(2);
  }
  auto c = db->prepare("SELECT (SELECT count(*) FROM campaigns), (SELECT count(*) FROM results)");
  c.step();
  s.campaigns = c.integer(0);
  s.results = c.integer(1);
  return s;
}

double Store::recent_mean_wall(int n) {
  ReadLease db(*this);
  auto q = db->prepare("SELECT avg(wall) FROM (SELECT wall FROM jobs WHERE state = 'done' AND wall IS NOT NULL "
                       "ORDER BY finished_at DESC LIMIT ?)");
  q.bind_all(n);
  q.step();
  return q.real(0);
}

std::int64_t Store::results_count(const std::string& campaign) {
  ReadLease db(*this);
  auto q = db->prepare("SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job WHERE j.campaign = ?");
  q.bind_all(campaign);
  q.step();
  return q.integer(0);
}

double Store::next_ready() {
  ReadLease db(*this);
  auto q = db->prepare("SELECT min(not_before) FROM jobs WHERE state = 'queued'");
  q.step();
  return q.real(0);
}

}  // namespace talus::orch
