// Fidelity studies in the store: each distinct scene run once as an ordinary job, results already
// stored reused instead of run again (by scene content), cancellation, and the migration of a
// store written by talusd schema version 1 (tests/daemon/fixtures/store-v1.sql: a 2D campaign
// with two done jobs and one queued, as `sqlite3 talus.db .dump` printed it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/study.h"
#include "schema.h"  // the version a migrated store ends at
#include "sqlite.h"
#include "store.h"
#include "temp_store.h"

using nlohmann::json;
using namespace talus::orch;
namespace fs = std::filesystem;
namespace common = talus::common;

namespace {

std::string fresh_db(const std::string& name) { return talus::test::fresh_db("store-study-" + name); }

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

const fs::path kSource = TALUS_SOURCE_DIR;

json small_study() { return read_json(kSource / "schemas" / "examples" / "studies" / "study-2d-small.json"); }

const json kMetrics = {{"max_f_boul", 1.0e6}, {"t_prime", 0.02}, {"window_forces", {5.0, 1.0}}, {"weight", 10.0}};
const json kRun = {{"wall", 0.5}, {"steps", 100}, {"grains", 48}};
const json kSeries = {{"columns", {"t"}}, {"rows", json::array()}};

// Claims and completes `n` queued jobs; returns their ids.
std::vector<std::string> complete_some(Store& s, int n) {
  std::vector<std::string> done;
  for (int i = 0; i < n; ++i) {
    const auto c = s.claim("w0", "", {}, now_seconds());
    if (!c) break;
    EXPECT_TRUE(s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds()));
    done.push_back(c->job);
  }
  return done;
}

std::int64_t jobs_rows(const std::string& db) {
  sql::Connection raw(db, false, 1000);
  auto q = raw.prepare("SELECT count(*) FROM jobs");
  q.step();
  return q.integer(0);
}

}  // namespace

TEST(StoreStudy, EachDistinctSceneIsOneQueuedJob) {
  const std::string db = fresh_db("distinct");
  Store s(db);
  const common::StudyPlan plan = common::plan_study(small_study());
  const Submitted sub = s.submit_study("{}", plan);
  EXPECT_TRUE(sub.created);
  EXPECT_EQ(sub.id, "st1");
  EXPECT_EQ(sub.reused, 0);
  const auto row = s.campaign(sub.id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->kind, kKindStudy);
  EXPECT_EQ(row->cases, std::int64_t(plan.variants.size()));
  EXPECT_EQ(row->counts.queued, std::int64_t(plan.runs.size()));
  // Variants share scenes: fewer runs than variants x locations.
  std::size_t asked = 0;
  for (const auto& v : plan.variants) asked += v.scenes.size();
  EXPECT_LT(plan.runs.size(), asked);
  const std::vector<StudyRun> runs = s.study_runs(sub.id);
  ASSERT_EQ(runs.size(), plan.runs.size());
  for (const StudyRun& r : runs) {
    EXPECT_FALSE(r.reused);
    EXPECT_EQ(r.state, JobState::queued);
    EXPECT_EQ(r.job.rfind("st1-", 0), 0u) << r.job;
  }
  // A study is not a campaign: the campaign listing leaves it out, the study listing has it.
  EXPECT_TRUE(s.campaigns().empty());
  EXPECT_EQ(s.campaigns({kKindStudy}).size(), 1u);
  // The same study again is the live one.
  const Submitted again = s.submit_study("{}", plan);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(again.id, "st1");
  EXPECT_EQ(jobs_rows(db), std::int64_t(plan.runs.size()));
}

TEST(StoreStudy, StoredResultsOfTheSameScenesAreReused) {
  const std::string db = fresh_db("reuse");
  Store s(db);
  const common::StudyPlan first = common::plan_study(small_study());
  s.submit_study("{}", first);
  const std::vector<std::string> done = complete_some(s, 5);
  ASSERT_EQ(done.size(), 5u);
  // Another study (another hash: a different cap on variants) over the same scenes.
  json spec = small_study();
  spec["max_variants"] = 40;
  const common::StudyPlan second = common::plan_study(spec);
  ASSERT_NE(second.hash, first.hash);
  ASSERT_EQ(second.runs, first.runs);
  const Submitted sub = s.submit_study("{}", second);
  EXPECT_TRUE(sub.created);
  EXPECT_EQ(sub.reused, 5);
  const auto row = s.campaign(sub.id);
  EXPECT_EQ(row->counts.queued, std::int64_t(second.runs.size()) - 5);  // only the others are run
  int reused = 0;
  for (const StudyRun& r : s.study_runs(sub.id)) {
    if (!r.reused) continue;
    ++reused;
    EXPECT_EQ(r.state, JobState::done);
    EXPECT_NE(std::find(done.begin(), done.end(), r.job), done.end()) << r.job;
    EXPECT_EQ(r.metrics, kMetrics);
  }
  EXPECT_EQ(reused, 5);
}

TEST(StoreStudy, CancelEndsItsQueuedRunsAndKeepsReusedResults) {
  Store s(fresh_db("cancel"));
  const common::StudyPlan first = common::plan_study(small_study());
  s.submit_study("{}", first);
  complete_some(s, 2);
  json spec = small_study();
  spec["max_variants"] = 40;
  const Submitted sub = s.submit_study("{}", common::plan_study(spec));
  const auto running = s.cancel(sub.id);
  ASSERT_TRUE(running);
  EXPECT_TRUE(running->empty());
  EXPECT_EQ(s.campaign(sub.id)->state(), "cancelled");
  Counts n;
  for (const StudyRun& r : s.study_runs(sub.id)) ++n[r.state];
  EXPECT_EQ(n.done, 2);
  EXPECT_EQ(n.cancelled, std::int64_t(first.runs.size()) - 2);
  // The first study's queued runs are its own: still queued.
  EXPECT_EQ(s.campaign("st1")->counts.queued, std::int64_t(first.runs.size()) - 2);
}

TEST(StoreStudy, VersionOneStoreIsMigrated) {
  const std::string db = fresh_db("v1");
  {
    std::ifstream f(kSource / "tests" / "daemon" / "fixtures" / "store-v1.sql");
    std::stringstream dump;
    dump << f.rdbuf();
    sql::Connection raw(db, true, 1000);
    raw.exec(dump.str());
  }
  Store s(db);
  const auto c = s.campaign("c1");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->kind, kKindCampaign);
  EXPECT_EQ(c->counts.done, 2);
  EXPECT_EQ(c->counts.queued, 1);
  EXPECT_EQ(s.campaigns().size(), 1u);
  {
    sql::Connection raw(db, false, 1000);
    auto q = raw.prepare("SELECT value FROM meta WHERE key = 'schema_version'");
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.text(0), std::to_string(schema::kVersion));
    auto h = raw.prepare("SELECT count(*) FROM jobs WHERE scene_hash IS NULL OR length(scene_hash) != 16");
    h.step();
    EXPECT_EQ(h.integer(0), 0);
    // Version 3: the old jobs claim in location order.
    auto r = raw.prepare("SELECT count(*) FROM jobs WHERE rank != location");
    r.step();
    EXPECT_EQ(r.integer(0), 0);
  }
  // The queued job of version 1 still runs, and the next campaign number follows the old ones.
  const auto claim = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(claim);
  EXPECT_EQ(claim->job, "c1-0-1");
  EXPECT_TRUE(s.complete(claim->job, claim->attempt, kMetrics, kRun, kSeries, now_seconds()));
  EXPECT_EQ(s.campaign("c1")->state(), "completed");
  const Submitted st = s.submit_study("{}", common::plan_study(small_study()));
  EXPECT_EQ(st.id, "st2");
}

// A study's jobs are keyed by the sample their scene asks for, its deposition included: the
// preparation study (deposition_method x seed) has one sample per combination, shared by its
// three locations, and its cut / seed 1 sample is the 2D diagram campaign's at the same H (a
// campaign without deposition options keeps its key; the default method is no option).
TEST(StoreStudy, SampleKeysFollowTheDeposition) {
  Store s(fresh_db("samples"));
  // The bundled study pins the settling step it was measured with (0.2); with the default one its
  // cut beds are the diagram's.
  json study = read_json(kSource / "schemas" / "examples" / "studies" / "study-2d-preparation.json");
  study["base"].erase("deposition");
  const common::StudyPlan plan = common::plan_study(study);
  const Submitted sub = s.submit_study("{}", plan);
  const Submitted diagram =
      s.submit("{}", plan_campaign(read_json(kSource / "schemas" / "examples" / "campaigns" / "campaign-2d-diagram.json"), {}));
  std::map<std::pair<std::string, long long>, std::set<std::string>> keys;  // (method, seed) -> sample keys
  const std::vector<JobRow> jobs = s.jobs(sub.id, std::nullopt, false);
  ASSERT_EQ(jobs.size(), 18u);
  for (const JobRow& j : jobs) {
    const json scene = s.job(j.id)->scene;
    const std::string method = scene.contains("deposition") ? scene["deposition"].value("method", "cut") : "cut";
    keys[{method, scene["medium"]["seed"].get<long long>()}].insert(j.sample);
    EXPECT_TRUE(s.sample(j.sample)) << j.sample;  // every key has its samples row
  }
  ASSERT_EQ(keys.size(), 6u);
  std::set<std::string> all;
  for (const auto& [combination, k] : keys) {
    EXPECT_EQ(k.size(), 1u) << combination.first << " seed " << combination.second;
    all.insert(k.begin(), k.end());
  }
  EXPECT_EQ(all.size(), 6u);
  std::string diagram_h20;
  for (const CaseSpec& c : s.cases(diagram.id))
    if (c.thickness_rm == 20) diagram_h20 = c.sample;
  auto key_of = [&](const std::string& method, long long seed) { return *keys[std::make_pair(method, seed)].begin(); };
  EXPECT_EQ(key_of("cut", 1), diagram_h20);
  EXPECT_NE(key_of("count", 1), diagram_h20);
  const auto row = s.sample(diagram_h20);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->jobs, 3 + 11 * 7);  // the study's three locations and the campaign's 11 radii x 7 locations
  EXPECT_TRUE(row->info.is_null());
  EXPECT_EQ(row->runs, 0);
}
