// The store's DDL and its version check (schema.h).
#include "schema.h"

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/scene_hash.h"
#include "job_state.h"
#include "records.h"

namespace talus::orch::schema {

namespace {

// @JOB_STATES@ is replaced by the quoted names of job_state.h, so the CHECK and the state
// machine cannot disagree; @CAMPAIGN_KIND@ by campaign.h's kKindCampaign.
const char* const kTemplate = R"sql(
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
  n_locations INTEGER NOT NULL,
  kind       TEXT NOT NULL DEFAULT @CAMPAIGN_KIND@,
  fidelity   TEXT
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
  state         TEXT NOT NULL CHECK (state IN (@JOB_STATES@)),
  attempts      INTEGER NOT NULL DEFAULT 0,
  not_before    REAL NOT NULL DEFAULT 0,
  queued_at     REAL NOT NULL,
  started_at    REAL,
  finished_at   REAL,
  worker        TEXT,
  error_code    TEXT,
  error_message TEXT,
  wall          REAL,
  particle_steps REAL,
  scene_hash    TEXT,
  rank          INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX IF NOT EXISTS jobs_campaign ON jobs(campaign, case_idx, location);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, not_before);
CREATE INDEX IF NOT EXISTS jobs_campaign_state ON jobs(campaign, state);
CREATE INDEX IF NOT EXISTS jobs_scene_hash ON jobs(scene_hash, state);
-- The jobs on a sample (GET /v1/samples counts them).
CREATE INDEX IF NOT EXISTS jobs_sample ON jobs(sample);
CREATE TABLE IF NOT EXISTS results (
  job     TEXT PRIMARY KEY REFERENCES jobs(id),
  metrics TEXT NOT NULL,
  run     TEXT NOT NULL,
  series  BLOB NOT NULL,
  created REAL NOT NULL,
  analysis BLOB  -- the run's analyses (zlib JSON, as series); NULL: the scene asked for none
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
-- The runs of a study (a campaigns row of kind 'study'): each distinct scene of its variants and
-- the job that runs or ran it, its own or a done job of another campaign or study.
CREATE TABLE IF NOT EXISTS study_runs (
  study      TEXT NOT NULL REFERENCES campaigns(id),
  scene_hash TEXT NOT NULL,
  job        TEXT NOT NULL REFERENCES jobs(id),
  PRIMARY KEY (study, scene_hash)
);
-- The pilot studies of a campaign in fidelity mode auto (orchestrator/pilot.h); its fidelity
-- column holds the choice once they are over (NULL until then: the campaign has no jobs yet).
CREATE TABLE IF NOT EXISTS pilots (
  campaign TEXT NOT NULL REFERENCES campaigns(id),
  study    TEXT NOT NULL REFERENCES campaigns(id),
  PRIMARY KEY (campaign, study)
);
-- The batch-scheduler task of an attempt (orchestrator/batch_tasks.h): a restarted talusd on the
-- Slurm backend re-adopts what is still queued or running there instead of requeueing it.
CREATE TABLE IF NOT EXISTS batch_tasks (
  job       TEXT NOT NULL REFERENCES jobs(id),
  attempt   INTEGER NOT NULL,
  batch_job TEXT NOT NULL,
  task      INTEGER NOT NULL,
  dir       TEXT NOT NULL,
  submitted REAL NOT NULL,
  node      TEXT,           -- where Slurm ran it (NULL until seen running)
  state     TEXT,           -- the scheduler's state of the task when last seen (squeue or sacct)
  seen      REAL,           -- when that was
  PRIMARY KEY (job, attempt)
);
CREATE TABLE IF NOT EXISTS samples (
  key          TEXT PRIMARY KEY,
  dimension    INTEGER NOT NULL,
  thickness_rm REAL NOT NULL,
  medium       TEXT NOT NULL,
  info         TEXT,
  first_used   REAL,
  last_used    REAL,
  runs         INTEGER NOT NULL DEFAULT 0,
  rebuilt      INTEGER NOT NULL DEFAULT 0  -- done jobs that found its cache file corrupt and deposited it again
);
)sql";

std::string build_ddl() {
  std::string states;
  for (JobState s : kJobStates) states += std::string(states.empty() ? "" : ",") + "'" + state_name(s) + "'";
  std::string out = kTemplate;
  const std::string mark = "@JOB_STATES@";
  out.replace(out.find(mark), mark.size(), states);
  const std::string kind = "@CAMPAIGN_KIND@";
  out.replace(out.find(kind), kind.size(), std::string("'") + kKindCampaign + "'");
  return out;
}

}  // namespace

const std::string& ddl() {
  static const std::string text = build_ddl();
  return text;
}

namespace {

// Version 1 -> 2: campaigns get their kind (every version-1 row is a campaign), jobs the content
// hash of their scene (computed here from the stored scene), and study_runs is created by the DDL.
void migrate_from_1(sql::Connection& db) {
  db.exec(std::string("ALTER TABLE campaigns ADD COLUMN kind TEXT NOT NULL DEFAULT '") + kKindCampaign + "'");
  db.exec("ALTER TABLE jobs ADD COLUMN scene_hash TEXT");
  std::vector<std::pair<std::string, std::string>> hashes;
  {
    auto q = db.prepare("SELECT id, scene FROM jobs");
    while (q.step()) hashes.emplace_back(q.text(0), common::scene_hash(nlohmann::json::parse(q.text(1))));
  }
  auto u = db.prepare("UPDATE jobs SET scene_hash = ? WHERE id = ?");
  for (const auto& [job, hash] : hashes) {
    u.bind_all(hash, job).run();
    u.reset();
  }
}

// Version 2 -> 3: jobs get the rank a case claims its locations in (adaptive campaigns: space
// filling); every earlier job ran in location order.
void migrate_from_2(sql::Connection& db) {
  db.exec("ALTER TABLE jobs ADD COLUMN rank INTEGER NOT NULL DEFAULT 0");
  db.exec("UPDATE jobs SET rank = location");
}

// Version 3 -> 4: campaigns get the automatic fidelity's choice (NULL: none, every earlier
// campaign ran at its fixed knobs); the pilots table is created by the DDL.
void migrate_from_3(sql::Connection& db) { db.exec("ALTER TABLE campaigns ADD COLUMN fidelity TEXT"); }
// Version 4 -> 5: batch_tasks, created by the DDL; nothing to change in the other tables.
// Whether `table` exists and has `column`.
bool has_column(sql::Connection& db, const std::string& table, const std::string& column) {
  auto q = db.prepare("SELECT count(*) FROM pragma_table_info(?) WHERE name = ?");
  q.bind_all(table, column);
  q.step();
  return q.integer(0) > 0;
}

bool has_table(sql::Connection& db, const std::string& table) {
  auto q = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?");
  q.bind_all(table);
  q.step();
  return q.integer(0) > 0;
}

// Version 5 -> 6: batch_tasks get the node, the scheduler's last seen state and when; samples
// the count of rebuilt cache files. (A table an older version lacks is created whole by the DDL.)
void migrate_to_6(sql::Connection& db) {
  if (has_table(db, "batch_tasks"))
    for (const char* c : {"node TEXT", "state TEXT", "seen REAL"})
      if (!has_column(db, "batch_tasks", std::string(c).substr(0, std::string(c).find(' '))))
        db.exec(std::string("ALTER TABLE batch_tasks ADD COLUMN ") + c);
  if (has_table(db, "samples") && !has_column(db, "samples", "rebuilt"))
    db.exec("ALTER TABLE samples ADD COLUMN rebuilt INTEGER NOT NULL DEFAULT 0");
}

// Version 6 -> 7: results get the analyses of the run (energy propagation, ...).
void migrate_to_7(sql::Connection& db) {
  if (has_table(db, "results") && !has_column(db, "results", "analysis"))
    db.exec("ALTER TABLE results ADD COLUMN analysis BLOB");
}

}  // namespace

void install(sql::Connection& db, const std::string& path) {
  sql::Transaction t(db);
  db.exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  std::optional<int> found;
  {
    auto q = db.prepare("SELECT value FROM meta WHERE key = 'schema_version'");
    if (q.step()) found = std::stoi(q.text(0));
  }
  if (found && *found == 1) migrate_from_1(db);
  if (found && *found <= 2 && *found >= 1) migrate_from_2(db);
  if (found && *found <= 3 && *found >= 1) migrate_from_3(db);
  if (found && *found <= 5 && *found >= 1) migrate_to_6(db);
  if (found && *found <= 6 && *found >= 1) migrate_to_7(db);
  if (found && (*found < 1 || *found > kVersion))
    throw std::runtime_error(path + ": store schema version " + std::to_string(*found) + ", this talusd knows " +
                             std::to_string(kVersion) + " (and migrates versions 1 to " +
                             std::to_string(kVersion - 1) + ")");
  db.exec(ddl());
  db.prepare("INSERT INTO meta(key, value) VALUES ('schema_version', ?) "
             "ON CONFLICT(key) DO UPDATE SET value = excluded.value")
      .bind_all(std::to_string(kVersion))
      .run();
  t.commit();
}

}  // namespace talus::orch::schema
