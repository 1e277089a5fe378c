// The SQLite store: campaigns, the job queue and its transitions, results stored exactly once,
// recovery after a crash, concurrent readers and writers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include "sqlite.h"  // a raw connection, to age the schema as an older talusd would have
#include "store.h"
#include "temp_store.h"

using nlohmann::json;
using namespace talus::orch;
namespace fs = std::filesystem;

namespace {

// Rows of the results table for a campaign's jobs, read straight from the file: the guarantee
// "one result per job" is about what is stored, whatever the store's own reads say.
std::int64_t results_rows(const std::string& db, const std::string& campaign) {
  sql::Connection raw(db, false, 1000);
  auto q = raw.prepare("SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job WHERE j.campaign = ?");
  q.bind_all(campaign);
  q.step();
  return q.integer(0);
}

std::string fresh_db(const std::string& name) { return talus::test::fresh_db("store-" + name); }

json spec(int thickness = 10) {
  return {{"name", "t"},
          {"dimension", 2},
          {"medium", {{"length", 4}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {8, thickness}}}},
          {"locations", {{"area", 1.0}, {"per_side", 3}}},
          {"run", {{"duration", 0.1}}}};
}

// spec()'s campaign submitted to a fresh store: its cases on two beds, H 8 and H 10 R_m.
struct TwoBeds {
  explicit TwoBeds(const std::string& name) : s(fresh_db(name)), p(plan_campaign(spec(), {})) { s.submit("x", p); }
  Store s;
  const Plan p;
  const std::string h8 = p.cases[0].sample, h10 = p.cases[1].sample;
};

const json kMetrics = {{"max_f_boul", 1.0e6}, {"t_prime", 0.02}, {"window_forces", {5.0, 1.0}}, {"weight", 10.0}};
const json kRun = {{"wall", 0.5}, {"steps", 100}, {"grains", 48}, {"sample", {{"porosity", 0.2}}}};
const json kSeries = {{"columns", {"t", "F_boul"}}, {"rows", {{0.0, 1.0}, {0.001, 2.5}, {0.002, nullptr}}}};

}  // namespace

TEST(Store, SubmitCreatesCampaignCasesAndJobs) {
  Store s(fresh_db("submit"));
  const json sp = spec();
  const Plan p = plan_campaign(sp, {});
  const std::string verbatim = sp.dump(2);
  const Submitted sub = s.submit(verbatim, p);
  EXPECT_TRUE(sub.created);
  EXPECT_EQ(sub.id, "c1");
  const auto c = s.campaign("c1");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->spec, verbatim);
  EXPECT_EQ(c->normalized, p.normalized);
  EXPECT_EQ(c->hash, p.hash);
  EXPECT_EQ(c->cases, 4);
  EXPECT_EQ(c->locations, 3);
  EXPECT_EQ(c->counts.queued, 12);
  EXPECT_EQ(c->counts.total(), 12);
  EXPECT_EQ(c->state(), "queued");
  const auto jobs = s.jobs("c1", std::nullopt, false);
  ASSERT_EQ(jobs.size(), 12u);
  EXPECT_EQ(jobs[0].id, "c1-0-0");
  EXPECT_EQ(jobs[11].id, "c1-3-2");
  const auto one = s.job("c1-2-1");
  ASSERT_TRUE(one);
  EXPECT_EQ(one->scene, job_scene(p, p.cases[2], p.locations[1]));
  EXPECT_EQ(s.cases("c1").size(), 4u);
  EXPECT_FALSE(s.campaign("c2"));
  EXPECT_FALSE(s.job("c1-9-9"));
}

TEST(Store, IdenticalSpecReturnsTheLiveCampaign) {
  Store s(fresh_db("dedupe"));
  const Plan p = plan_campaign(spec(), {});
  EXPECT_TRUE(s.submit("a", p).created);
  const Submitted again = s.submit("b", p);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(again.id, "c1");
  EXPECT_TRUE(s.submit("c", plan_campaign(spec(12), {})).created);  // other content
  ASSERT_TRUE(s.cancel("c1"));
  const Submitted after = s.submit("d", p);  // a cancelled campaign may be run again
  EXPECT_TRUE(after.created);
  EXPECT_EQ(after.id, "c3");
  EXPECT_EQ(s.campaigns().size(), 3u);
}

TEST(Store, ClaimTakesEveryCasesFirstLocationFirstOnAFreeSampleHeldOneFirst) {
  TwoBeds beds("claim");
  auto& [s, p, h8, h10] = beds;
  const double now = now_seconds();
  auto a = s.claim("w0", "", {}, now);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->job, "c1-0-0");
  EXPECT_EQ(a->attempt, 1);
  EXPECT_EQ(a->sample, h8);
  // Another worker avoids the sample w0 is on.
  auto b = s.claim("w1", "", {h8}, now);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->sample, h10);
  // Rank by rank over the free samples: case 2 (the same thickness as case 0) gets its first
  // location before case 0 its second; case 3 is on w1's busy sample and waits.
  std::vector<std::string> got;
  for (int i = 0; i < 5; ++i) {
    auto c = s.claim("w0", h8, {h10}, now);
    ASSERT_TRUE(c);
    got.push_back(c->job);
    EXPECT_EQ(c->sample, h8) << c->job;
  }
  EXPECT_EQ(got, (std::vector<std::string>{"c1-2-0", "c1-0-1", "c1-2-1", "c1-0-2", "c1-2-2"}));
  // Within a rank the held sample comes first: w1, on h10, takes case 3's first location
  // before case 1's second although case 1 comes first.
  auto d = s.claim("w1", h10, {h8}, now);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->job, "c1-3-0");
  EXPECT_EQ(s.campaign("c1")->counts.running, 8);
}

// A sample another worker is still depositing is not claimed (the second worker would deposit
// the same bed beside it) unless a done job has used it already (its cache file is written);
// other samples still come first, and waiting ends once the depositing worker is past it.
TEST(Store, ClaimWaitsForASampleAnotherWorkerDeposits) {
  TwoBeds beds("claim-preparing");
  auto& [s, p, h8, h10] = beds;
  const double now = now_seconds();
  auto a = s.claim("w0", "", {}, now);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->sample, h8);
  auto b = s.claim("w1", "", {h8}, now, {h8});  // h8 being deposited: the other bed
  ASSERT_TRUE(b);
  ASSERT_EQ(b->sample, h10);
  // Both beds being deposited, and nothing else queued: no claim, though jobs are queued.
  EXPECT_FALSE(s.claim("w2", "", {h8, h10}, now, {h8, h10}));
  EXPECT_GT(s.campaign("c1")->counts.queued, 0);
  // w0 is past h8's deposition: its jobs may be claimed again (the cache file is there).
  auto c = s.claim("w2", "", {h8, h10}, now, {h10});
  ASSERT_TRUE(c);
  EXPECT_EQ(c->sample, h8);
  // A sample a done job has used is in the cache, whatever the other worker is doing.
  ASSERT_TRUE(s.complete(b->job, b->attempt, kMetrics, kRun, kSeries, now));
  auto d = s.claim("w3", "", {h8, h10}, now, {h8, h10});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->sample, h10);
}

TEST(Store, ResultIsStoredOnceAndOnlyForTheRunningAttempt) {
  Store s(fresh_db("complete"));
  s.submit("x", plan_campaign(spec(), {}));
  auto c = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(c);
  EXPECT_FALSE(s.complete(c->job, c->attempt + 1, kMetrics, kRun, kSeries, now_seconds()));  // stale attempt
  EXPECT_TRUE(s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds()));
  EXPECT_FALSE(s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds()));  // twice
  EXPECT_FALSE(s.fail(c->job, c->attempt, "internal", "late", std::nullopt, now_seconds()));
  EXPECT_EQ(results_rows(s.path(), "c1"), 1);
  const auto j = s.job(c->job);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->state, JobState::done);
  EXPECT_EQ(j->metrics, kMetrics);
  EXPECT_DOUBLE_EQ(j->wall, 0.5);
  EXPECT_DOUBLE_EQ(j->particle_steps, 4800);
  EXPECT_EQ(*s.series(c->job), kSeries);
  EXPECT_FALSE(s.series("c1-0-1"));
  EXPECT_DOUBLE_EQ(s.stats().particle_steps, 4800);
  const auto h = s.attempts(c->job);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].outcome, "done");
}

TEST(Store, FailuresAreRetriedAfterTheBackoffThenFailWithTheReason) {
  Store s(fresh_db("retry"));
  json sp = spec();
  sp["grid"]["boulder_radius_rm"] = {1};
  sp["grid"]["thickness_rm"] = {8};
  sp["locations"]["per_side"] = 1;
  s.submit("x", plan_campaign(sp, {}));
  const double t0 = now_seconds();
  auto a = s.claim("w0", "", {}, t0);
  ASSERT_TRUE(a);
  EXPECT_TRUE(s.fail(a->job, 1, "worker_crashed", "killed by signal 9", t0 + 100, t0));
  auto j = s.job(a->job);
  EXPECT_EQ(j->state, JobState::queued);
  EXPECT_EQ(*j->error_code, "worker_crashed");
  EXPECT_FALSE(s.claim("w0", "", {}, t0 + 50));  // still in its backoff
  EXPECT_NEAR(s.next_ready(), t0 + 100, 1e-3);
  auto b = s.claim("w0", "", {}, t0 + 101);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->attempt, 2);
  EXPECT_TRUE(s.fail(b->job, 2, "timeout", "no progress within 60 s (gave up after 2 attempts)", std::nullopt, t0 + 102));
  j = s.job(a->job);
  EXPECT_EQ(j->state, JobState::failed);
  EXPECT_EQ(*j->error_code, "timeout");
  EXPECT_NE(j->error_message->find("gave up"), std::string::npos);
  EXPECT_EQ(j->attempts, 2);
  const auto h = s.attempts(a->job);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].outcome, "retry");
  EXPECT_EQ(h[1].outcome, "failed");
  EXPECT_EQ(s.campaign("c1")->state(), "completed");
}

TEST(Store, CancelStopsTheQueueAndReportsRunningJobs) {
  Store s(fresh_db("cancel"));
  s.submit("x", plan_campaign(spec(), {}));
  auto a = s.claim("w0", "", {}, now_seconds());
  auto late = s.claim("w1", "", {}, now_seconds());
  ASSERT_TRUE(a && late);
  const auto running = s.cancel("c1");
  ASSERT_TRUE(running);
  EXPECT_EQ(running->size(), 2u);
  EXPECT_FALSE(s.claim("w0", "", {}, now_seconds()));
  auto c = s.campaign("c1");
  EXPECT_EQ(c->counts.cancelled, 10);
  EXPECT_EQ(c->counts.running, 2);
  EXPECT_EQ(c->state(), "cancelled");
  // A running job that fails (a worker answering the cancel, or any error) ends `cancelled`.
  EXPECT_TRUE(s.fail(a->job, a->attempt, "cancelled", "cancelled", std::nullopt, now_seconds()));
  EXPECT_EQ(s.job(a->job)->state, JobState::cancelled);
  // One whose result arrives anyway keeps it: nothing computed is lost.
  EXPECT_TRUE(s.complete(late->job, late->attempt, kMetrics, kRun, kSeries, now_seconds()));
  EXPECT_EQ(s.job(late->job)->state, JobState::done);
  EXPECT_EQ(s.series(late->job), kSeries);
  EXPECT_EQ(s.campaign("c1")->state(), "cancelled");
  EXPECT_FALSE(s.cancel("c7"));
  // Nothing left to run: cancel changes nothing.
  json one = spec();
  one["grid"]["thickness_rm"] = {9};
  one["grid"]["boulder_radius_rm"] = {1};
  one["locations"]["per_side"] = 1;
  s.submit("y", plan_campaign(one, {}));
  auto b = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(b);
  EXPECT_TRUE(s.complete(b->job, b->attempt, kMetrics, kRun, kSeries, now_seconds()));
  EXPECT_EQ(s.cancel("c2")->size(), 0u);
  EXPECT_EQ(s.campaign("c2")->state(), "completed");
}

TEST(Store, RecoveryRequeuesWhatADeadDaemonLeftRunning) {
  const std::string db = fresh_db("recover");
  std::string job;
  {
    Store s(db);
    s.submit("x", plan_campaign(spec(), {}));
    auto a = s.claim("w0", "", {}, now_seconds());
    auto b = s.claim("w1", "", {}, now_seconds());
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(s.complete(b->job, b->attempt, kMetrics, kRun, kSeries, now_seconds()));
    job = a->job;
    // The daemon dies here: no transition for a.
  }
  Store s(db);
  EXPECT_EQ(s.recover(), 1);
  const auto j = s.job(job);
  EXPECT_EQ(j->state, JobState::queued);
  EXPECT_EQ(j->attempts, 0);  // the interrupted attempt does not count
  EXPECT_EQ(s.attempts(job).back().outcome, "interrupted");
  EXPECT_EQ(results_rows(s.path(), "c1"), 1);
  EXPECT_EQ(s.recover(), 0);
  auto again = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->job, job);
  EXPECT_EQ(again->attempt, 1);
}

TEST(Store, ConcurrentReadersAndWritersNeverSeeBusy) {
  Store s(fresh_db("concurrent"), 4);
  json sp = spec();
  sp["locations"]["per_side"] = 25;
  s.submit("x", plan_campaign(sp, {}));
  std::atomic<int> errors{0}, done{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int w = 0; w < 3; ++w)
    threads.emplace_back([&, w] {
      try {
        while (auto c = s.claim("w" + std::to_string(w), "", {}, now_seconds())) {
          if (s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds())) ++done;
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        ++errors;
      }
    });
  for (int r = 0; r < 6; ++r)
    threads.emplace_back([&] {
      try {
        while (!stop) {
          s.campaigns();
          s.jobs("c1", std::nullopt, true);
          s.stats();
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        ++errors;
      }
    });
  for (int w = 0; w < 3; ++w) threads[std::size_t(w)].join();
  stop = true;
  for (std::size_t i = 3; i < threads.size(); ++i) threads[i].join();
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(done, 100);
  EXPECT_EQ(results_rows(s.path(), "c1"), 100);
  EXPECT_EQ(s.campaign("c1")->state(), "completed");
}

TEST(Store, SeriesCompression) {
  std::string text;
  for (int i = 0; i < 10000; ++i) text += std::to_string(i * 0.5) + ",";
  const std::string z = deflate_text(text);
  EXPECT_LT(z.size(), text.size() / 2);
  EXPECT_EQ(inflate_text(z), text);
  EXPECT_EQ(inflate_text(deflate_text("")), "");
  EXPECT_THROW(inflate_text("short"), std::runtime_error);
}

TEST(Store, SchemaOfAnotherVersionIsRefused) {
  const std::string db = fresh_db("schema");
  { Store s(db); }
  {
    sql::Connection raw(db, false, 1000);
    raw.exec("UPDATE meta SET value = '99' WHERE key = 'schema_version'");
  }
  try {
    Store s(db);
    ADD_FAILURE() << "a store of schema version 99 was opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("store schema version 99"), std::string::npos) << e.what();
  }
}

// A store of version 5 (batch tasks without what the scheduler said of them) opens with its
// tasks kept, and what is noted of them afterwards reads back, on the job and its history.
TEST(Store, VersionFiveBatchTasksAreMigratedAndKeepTheirTasks) {
  const std::string db = fresh_db("v5");
  std::string job;
  int attempt = 0;
  {
    Store s(db);
    s.submit("x", plan_campaign(spec(), {}));
    const auto c = s.claim("w0", "", {}, now_seconds());
    ASSERT_TRUE(c);
    job = c->job;
    attempt = c->attempt;
    s.batch().record({BatchTask::submitted_now(job, attempt, "4242", 7, "/spool/a1", 100)});
  }
  {
    sql::Connection raw(db, false, 1000);
    for (const char* column : {"node", "state", "seen"})
      raw.exec(std::string("ALTER TABLE batch_tasks DROP COLUMN ") + column);
    raw.exec("UPDATE meta SET value = '5' WHERE key = 'schema_version'");
  }
  Store s(db);
  const auto before = s.batch().of(job, attempt);
  ASSERT_TRUE(before);
  EXPECT_EQ(before->batch_job, "4242");
  EXPECT_EQ(before->task, 7);
  EXPECT_EQ(before->state, "");
  EXPECT_TRUE(std::isnan(before->seen));
  BatchTask seen = *before;
  seen.state = "RUNNING";
  seen.node = "n1";
  seen.seen = 200;
  s.batch().note_seen({seen});
  const auto row = s.job(job);
  ASSERT_TRUE(row && row->batch);
  EXPECT_EQ(row->batch->state, "RUNNING");
  EXPECT_EQ(row->batch->node, "n1");
  EXPECT_EQ(row->batch->seen, 200);
  EXPECT_EQ(*row->worker, "slurm 4242_7 on n1");
  // A later state without a node keeps the node.
  seen.state = "COMPLETED";
  seen.node = "";
  s.batch().note_seen({seen});
  EXPECT_EQ(s.job(job)->batch->node, "n1");
  EXPECT_EQ(s.job(job)->batch->state, "COMPLETED");
}

TEST(Store, TheQueueAndTheReadsAreTheStoresOwn) {
  Store s(fresh_db("layers"));
  const Submitted sub = s.queue().submit("x", plan_campaign(spec(), {}));
  EXPECT_EQ(s.reads().campaign(sub.id)->counts.queued, 12);
  const auto c = s.queue().claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(c);
  EXPECT_TRUE(s.queue().requeue(c->job, c->attempt, "test", now_seconds()));
  const auto j = s.job(c->job);
  EXPECT_EQ(j->state, JobState::queued);
  EXPECT_EQ(j->attempts, 0);  // an interrupted attempt does not count
  EXPECT_EQ(s.attempts(c->job).back().outcome, "interrupted");
  EXPECT_FALSE(s.queue().requeue(c->job, c->attempt, "twice", now_seconds()));
}

// Adaptive locations: one case of 49 locations (2D, along the central segment). Claims come in
// space-filling order (the centre first, then the farthest point: an end), and the case stops
// adding locations at the first done count whose exact interval, at the per-look level
// 0.9754108928 (49 looks at p_cri 0.6, deploy/bench/adaptive_locations.py), lies wholly on one
// side of p_cri = 0.6. With every location alike that count has a closed form: all bouncing, the
// lower end (a/2)^(1/n) >= 0.6; none, the upper end 1 - (a/2)^(1/n) < 0.6 (a = 1 - that level):
// n = 9 and n = 5. A campaign without `adaptive` runs all.
TEST(Store, AdaptiveCaseStopsAddingLocationsOnceItsVerdictIsSignificant) {
  const double a = 1 - 0.9754108928;
  const int n_bounce = int(std::ceil(std::log(a / 2) / std::log(0.6)));
  const int n_none = int(std::floor(std::log(a / 2) / std::log(0.4))) + 1;
  ASSERT_EQ(n_bounce, 9);
  ASSERT_EQ(n_none, 5);
  const json no_bounce = {{"t_prime", 0.02}, {"window_forces", {5.0, 5.0}}, {"weight", 10.0}};
  struct Run {
    bool adaptive;
    json metrics;
    int expected_done;
  };
  int k = 0;
  for (const Run& r : {Run{true, kMetrics, n_bounce}, Run{true, no_bounce, n_none}, Run{false, kMetrics, 49}}) {
    Store s(fresh_db("adaptive" + std::to_string(k++)));
    json sp = spec();
    sp["grid"] = {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}};
    sp["locations"] = {{"area", 2.0}, {"per_side", 49}, {"adaptive", r.adaptive}};
    s.submit("x", plan_campaign(sp, {}));
    int done = 0;
    std::vector<int> order;
    while (auto c = s.claim("w0", "", {}, now_seconds())) {
      order.push_back(s.job(c->job)->location);
      ASSERT_TRUE(s.complete(c->job, c->attempt, r.metrics, kRun, kSeries, now_seconds()));
      ++done;
    }
    EXPECT_EQ(done, r.expected_done) << "adaptive " << r.adaptive;
    const CampaignRow row = *s.campaign("c1");
    EXPECT_EQ(row.counts.done, r.expected_done);
    EXPECT_EQ(row.counts.cancelled, 49 - r.expected_done);
    EXPECT_EQ(row.state(), "completed");
    if (r.adaptive) {
      ASSERT_GE(order.size(), 2u);
      EXPECT_EQ(order[0], 24);  // the centre
      EXPECT_EQ(order[1], 0);   // an end, the lower index of the two
      EXPECT_EQ(order[2], 48);
      for (const JobRow& j : s.jobs("c1", 0, false))
        if (j.state == JobState::cancelled) {
          EXPECT_EQ(j.error_code, std::optional<std::string>(kNotNeeded));
          EXPECT_NE(j.error_message.value_or("").find("significant after " + std::to_string(done) + " of 49"),
                    std::string::npos)
              << j.error_message.value_or("");
        }
    } else {
      for (int i = 0; i < 49; ++i) EXPECT_EQ(order[std::size_t(i)], i);
    }
  }
}

// Curtailment: a case of 49 whose bounce fraction stays near p_cri = 0.6 never gets a significant
// interval, but the case bounces only if at least 30 of its 49 locations do (29.4 is the
// threshold), so its verdict is known for good once 20 locations did not bounce (no bounce), or
// once 30 did (bounce): the queued rest end cancelled `verdict_settled`. Alternating b, n, b, n
// from the first claim: the 20th non-bounce is the 40th result. Three bounces then one not: the
// 30th bounce is the 39th result. A random set of sequences checks the stop never shows another
// verdict than all 49 locations give.
TEST(Store, AdaptiveCaseStopsOnceItsRemainingLocationsCannotChangeItsVerdict) {
  const json no_bounce = {{"t_prime", 0.02}, {"window_forces", {5.0, 5.0}}, {"weight", 10.0}};
  struct Run {
    std::vector<bool> bounces;  // by claim
    int expected_done = -1;     // -1: not checked
  };
  std::vector<Run> runs;
  {
    Run alternate, three_one;
    for (int i = 0; i < 49; ++i) {
      alternate.bounces.push_back(i % 2 == 0);
      three_one.bounces.push_back(i % 4 != 3);
    }
    alternate.expected_done = 40;
    three_one.expected_done = 39;
    runs = {alternate, three_one};
    std::mt19937 rng(7);
    for (int k = 0; k < 24; ++k) {
      const double p = std::uniform_real_distribution<double>(0.3, 0.9)(rng);
      Run r;
      for (int i = 0; i < 49; ++i) r.bounces.push_back(std::bernoulli_distribution(p)(rng));
      runs.push_back(r);
    }
  }
  int settled = 0, k = 0;
  for (const Run& r : runs) {
    Store s(fresh_db("curtail" + std::to_string(k++)));
    json sp = spec();
    sp["grid"] = {{"boulder_radius_rm", {1}}, {"thickness_rm", {8}}};
    sp["locations"] = {{"area", 2.0}, {"per_side", 49}, {"adaptive", true}};
    s.submit("x", plan_campaign(sp, {}));
    int done = 0, bounced = 0;
    while (auto c = s.claim("w0", "", {}, now_seconds())) {
      const bool b = r.bounces[std::size_t(done)];
      ASSERT_TRUE(s.complete(c->job, c->attempt, b ? kMetrics : no_bounce, kRun, kSeries, now_seconds()));
      bounced += b;
      ++done;
    }
    int all = 0;
    for (bool b : r.bounces) all += b;
    const bool settled_here = [&] {
      for (const JobRow& j : s.jobs("c1", 0, false))
        if (j.state == JobState::cancelled) return j.error_code == std::optional<std::string>(kSettled);
      return false;
    }();
    if (r.expected_done >= 0) {
      EXPECT_EQ(done, r.expected_done);
      EXPECT_TRUE(settled_here);
      for (const JobRow& j : s.jobs("c1", 0, false)) {
        if (j.state != JobState::cancelled) continue;
        EXPECT_NE(j.error_message.value_or("").find("settled after " + std::to_string(done) + " of 49"),
                  std::string::npos)
            << j.error_message.value_or("");
      }
    }
    if (settled_here) {
      ++settled;
      EXPECT_EQ(bounced * 10 >= done * 6, all >= 30) << "run " << k << ": " << bounced << " of " << done;
    }
    EXPECT_EQ(s.campaign("c1")->state(), "completed");
  }
  EXPECT_GE(settled, 10);  // most of the random near-p_cri sequences end settled, not significant
}

// A store of version 6 (results without analyses) opens with its results kept: an earlier
// result reads back with no analysis, a new one keeps what it was given.
TEST(Store, VersionSixResultsAreMigratedAndNewOnesKeepTheirAnalysis) {
  const std::string db = fresh_db("v6");
  std::string old_job;
  {
    Store s(db);
    s.submit("x", plan_campaign(spec(), {}));
    const auto c = s.claim("w0", "", {}, now_seconds());
    ASSERT_TRUE(c);
    old_job = c->job;
    ASSERT_TRUE(s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds()));
  }
  {
    sql::Connection raw(db, false, 1000);
    raw.exec("ALTER TABLE results DROP COLUMN analysis");
    raw.exec("UPDATE meta SET value = '6' WHERE key = 'schema_version'");
  }
  Store s(db);
  ASSERT_TRUE(s.analysis(old_job));
  EXPECT_TRUE(s.analysis(old_job)->is_null());
  EXPECT_EQ(s.series(old_job), kSeries);
  const auto c = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(c);
  const json analysis = {{"energy_propagation", {{"columns", {"ek"}}, {"frames", json::array()}}}};
  ASSERT_TRUE(s.complete(c->job, c->attempt, kMetrics, kRun, kSeries, now_seconds(), analysis));
  EXPECT_EQ(s.analysis(c->job), analysis);
  EXPECT_FALSE(s.analysis("x-9-9"));  // no result: nothing, not null
}
