// The store's DDL and its version check (schema.h).
#include "schema.h"

#include <stdexcept>

#include "job_state.h"

namespace talus::orch::schema {

namespace {

// @JOB_STATES@ is replaced by the quoted names of job_state.h, so the CHECK and the state
// machine cannot disagree.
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

std::string build_ddl() {
  std::string states;
  for (JobState s : kJobStates) states += std::string(states.empty() ? "" : ",") + "'" + state_name(s) + "'";
  std::string out = kTemplate;
  const std::string mark = "@JOB_STATES@";
  out.replace(out.find(mark), mark.size(), states);
  return out;
}

}  // namespace

const std::string& ddl() {
  static const std::string text = build_ddl();
  return text;
}

void install(sql::Connection& db, const std::string& path) {
  sql::Transaction t(db);
  db.exec(ddl());
  auto q = db.prepare("SELECT value FROM meta WHERE key = 'schema_version'");
  if (q.step()) {
    if (std::stoi(q.text(0)) != kVersion)
      throw std::runtime_error(path + ": store schema version " + q.text(0) + ", this talusd knows " +
                               std::to_string(kVersion));
  } else {
    db.prepare("INSERT INTO meta(key, value) VALUES ('schema_version', ?)").bind_all(std::to_string(kVersion)).run();
  }
  t.commit();
}

}  // namespace talus::orch::schema
