// The store's SQL schema, in one place (schema.cpp holds every CREATE): campaigns (spec verbatim
// and normalized, content hash, kind: a diagram campaign or a fidelity study), cases, jobs (the
// queue: state, attempts, backoff, timings, worker, error, the content hash of the scene), results
// (one row per job at most: its primary key is the job; the analyses the scene asked for, compressed), attempts (the history of every attempt),
// the runs of each study (the job of each distinct scene), the pilot studies of the campaigns in
// fidelity mode auto, the batch-scheduler tasks of attempts (Slurm backend), and prepared samples.
//
// Invariants the DDL itself keeps: a job's state is one of job_state.h's names (CHECK); a job has
// at most one result (results.job is the primary key, so a second insert fails the transaction
// instead of storing twice); one live campaign per content hash (a partial unique index). A file of
// an earlier version is migrated in place, in the transaction that opens it (the kind and scene-hash
// columns added and filled, ...); a file of a later version is refused.
// Proved by tests/daemon/test_store.cpp (Store.ResultIsStoredOnceAndOnlyForTheRunningAttempt,
// Store.IdenticalSpecReturnsTheLiveCampaign, Store.SchemaOfAnotherVersionIsRefused,
// Store.VersionOneStoreIsMigrated).
#pragma once
#include <string>

#include "sqlite.h"

namespace talus::orch::schema {

// Kept in meta.schema_version; bump it with any change of the tables below.
inline constexpr int kVersion = 7;

// The DDL (every statement IF NOT EXISTS, so it runs on a new or an existing file).
const std::string& ddl();

// Creates what is missing and records or checks the version, in one transaction on the write
// connection. Throws std::runtime_error naming `path` for a file of another version.
void install(sql::Connection& db, const std::string& path);

}  // namespace talus::orch::schema
