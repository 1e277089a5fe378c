// Automatic fidelity (orchestrator/pilot.h, pilot_store.h): the pilot a campaign in mode auto
// runs on its bounding cases, the choice from the pilot's runs, and the store's path from a
// piloting campaign (no jobs) to one queued at the choice, exactly once.
//
// The pilot runs are answered here with made-up results whose max F_boul is the reference's
// times (1 + a chosen error) and whose cost is set by the scene's knobs, so the right choice is
// known beforehand: the cheapest candidate whose error is within the tolerance and whose
// verdicts agree on every pilot case.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>

#include "campaign.h"
#include "pilot.h"
#include "pilot_store.h"
#include "store.h"
#include "temp_store.h"

using nlohmann::json;
using namespace talus::orch;
namespace fs = std::filesystem;
namespace common = talus::common;

namespace {

std::string fresh_db(const std::string& name) { return talus::test::fresh_db("pilot-" + name); }

// 2 x 3 cases (corners: 4 of them), 4 locations on a 4 m 2D bed; mode auto with the defaults.
json auto_campaign() {
  return {{"name", "auto"},
          {"dimension", 2},
          {"medium", {{"length", 4}, {"seed", 1}}},
          {"grid", {{"boulder_radius_rm", {1, 2}}, {"thickness_rm", {8, 9, 10}}}},
          {"locations", {{"area", 1.0}, {"per_side", 4}}},
          {"run", {{"duration", 0.1}, {"series_interval", 0.001}}},
          {"criteria", {{"alpha_cri", 0.2}, {"p_cri", 0.6}, {"window", 0.02}}},
          {"fidelity", {{"mode", "auto"}}}};
}

std::set<std::string> pointers(const std::vector<Violation>& v) {
  std::set<std::string> out;
  for (const Violation& x : v) out.insert(x.pointer);
  return out;
}

// A made-up result for a scene: max F_boul 1e6 x (1 + error(scene)); it bounces (the smallest
// window force 1 N below alpha_cri W = 2 N) unless flip(scene); steps 100 / f and 100 grains on
// the fixed box, 40 on the auto one.
struct Answer {
  std::function<double(const json& scene)> error = [](const json&) { return 0.0; };
  std::function<bool(const json& scene)> flip = [](const json&) { return false; };
};

json metrics_for(const json& scene, const Answer& a) {
  return {{"max_f_boul", 1.0e6 * (1 + a.error(scene))},
          {"t_prime", 0.02},
          {"window_forces", a.flip(scene) ? json{5.0, 5.0} : json{5.0, 1.0}},
          {"weight", 10.0}};
}

json run_for(const json& scene) {
  const double f = scene["fidelity"]["time_step_factor"].get<double>();
  const bool automatic = scene["fidelity"]["domain"] == "auto";
  return {{"wall", 0.5}, {"steps", std::round(100 / f)}, {"grains", automatic ? 40 : 100}};
}

double tsf(const json& scene) { return scene["fidelity"]["time_step_factor"].get<double>(); }
bool auto_domain(const json& scene) { return scene["fidelity"]["domain"] == "auto"; }

// The pilot studies of `spec` with every run answered by `a` (no store).
std::vector<PilotStudy> answered(const Plan& plan, const Pilot& pilot, const Answer& a) {
  std::vector<PilotStudy> out;
  int k = 0;
  for (const PilotCase& c : pilot.cases) {
    PilotStudy s{"st" + std::to_string(++k), common::plan_study(c.study), {}};
    for (const auto& [hash, scene] : s.plan.scenes) {
      common::RunOutcome o;
      o.ok = true;
      o.metrics = metrics_for(scene, a);
      o.run = run_for(scene);
      s.outcomes[hash] = o;
    }
    out.push_back(std::move(s));
  }
  (void)plan;
  return out;
}

// The errors of the candidates: within 5 % except f = 0.4 on the fixed box; the cheapest one
// (f = 0.4, auto) flips a verdict on the thickest layer of the large boulder.
const Answer kAnswer = [] {
  Answer a;
  a.error = [](const json& s) {
    const double f = tsf(s);
    if (f == 0.2) return auto_domain(s) ? 0.01 : 0.0;
    if (f == 0.3) return auto_domain(s) ? 0.04 : 0.03;
    return auto_domain(s) ? 0.02 : 0.08;
  };
  a.flip = [](const json& s) {
    return tsf(s) == 0.4 && auto_domain(s) && s["boulder"]["radius_rm"] == 2 && s["medium"]["thickness_rm"] == 10;
  };
  return a;
}();

const json* candidate(const json& choice, const json& settings) {
  for (const json& c : choice["candidates"])
    if (c["settings"] == settings) return &c;
  return nullptr;
}

// Claims and completes every queued job with kAnswer's results; returns how many.
int answer_all(Store& s, const Answer& a = kAnswer) {
  int n = 0;
  while (const auto c = s.claim("w0", "", {}, now_seconds())) {
    EXPECT_TRUE(s.complete(c->job, c->attempt, metrics_for(c->scene, a), run_for(c->scene), json::object(),
                           now_seconds()));
    ++n;
  }
  return n;
}

std::vector<std::pair<std::string, common::StudyPlan>> pilot_plans(const Pilot& p) {
  std::vector<std::pair<std::string, common::StudyPlan>> out;
  for (const PilotCase& c : p.cases) out.emplace_back(c.study.dump(), common::plan_study(c.study));
  return out;
}

}  // namespace

TEST(Pilot, BoundingCasesAtTheCandidatesOfTheKnobsNotPinned) {
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  EXPECT_TRUE(auto_fidelity(plan.normalized));
  const Pilot p = plan_pilot(plan, spec);
  EXPECT_EQ(p.tuned, (std::vector<std::string>{"time_step_factor", "domain"}));
  EXPECT_TRUE(p.pinned.empty());
  // The corners of the grid: R_b 1 and 2 on H 8 and 10; H 9 is inside.
  ASSERT_EQ(p.cases.size(), 4u);
  std::set<std::pair<double, double>> corners;
  for (const PilotCase& c : p.cases) corners.insert({c.radius_rm, c.thickness_rm});
  EXPECT_EQ(corners, (std::set<std::pair<double, double>>{{1, 8}, {1, 10}, {2, 8}, {2, 10}}));
  const common::StudyPlan sp = common::plan_study(p.cases.front().study);
  // A grid of 3 factors x 2 domains (one of them the reference's settings) plus the reference.
  EXPECT_EQ(sp.variants.size(), 7u);
  EXPECT_EQ(sp.reference().settings["time_step_factor"], 0.2);
  EXPECT_EQ(sp.reference().settings["domain"], 4.0);  // the campaign's box
  // Three locations, the first nearest the centre.
  ASSERT_EQ(sp.reference().locations.size(), 3u);
  EXPECT_NEAR(std::abs(sp.reference().locations[0].dx), 1.0 / 6, 1e-12);
  // The pilot's scenes carry no pilot fields: they are ordinary impact scenes, and all of a case
  // are on one bed (the fixed box and the auto domain cut from it: one sample, one deposition).
  std::set<std::string> samples;
  for (const auto& [hash, scene] : sp.scenes) {
    EXPECT_FALSE(scene["fidelity"].contains("mode"));
    EXPECT_FALSE(scene["fidelity"].contains("auto"));
    samples.insert(sample_key(2, scene["medium"], scene["medium"]["thickness_rm"].get<double>(), json::object()));
  }
  EXPECT_EQ(samples.size(), 1u);
  // So is a study's fixed box written as 4.0 on a base of 4: the same number, the same sample.
  json study = p.cases.front().study;
  study["axes"]["domain"] = {4.0, "auto"};
  std::set<std::string> keys;
  for (const auto& [hash, scene] : common::plan_study(study).scenes)
    keys.insert(sample_key(2, scene["medium"], scene["medium"]["thickness_rm"].get<double>(), json::object()));
  EXPECT_EQ(keys.size(), 1u);

  // A knob written in the spec is pinned: not tuned, and every pilot scene has it.
  json pinned = spec;
  pinned["fidelity"]["time_step_factor"] = 0.3;
  const Plan pp = plan_campaign(pinned, {});
  const Pilot q = plan_pilot(pp, pinned);
  EXPECT_EQ(q.tuned, (std::vector<std::string>{"domain"}));
  EXPECT_EQ(q.pinned, (json{{"time_step_factor", 0.3}}));
  for (const auto& [hash, scene] : common::plan_study(q.cases.front().study).scenes) EXPECT_EQ(tsf(scene), 0.3);
}

TEST(Pilot, ImpossiblePilotsAreRefusedAtTheirPointer) {
  json all_pinned = auto_campaign();
  all_pinned["fidelity"]["time_step_factor"] = 0.2;
  all_pinned["fidelity"]["domain"] = "fixed";
  EXPECT_EQ(pointers(campaign_violations(all_pinned, {})), std::set<std::string>{"/fidelity/mode"});

  json one_candidate = auto_campaign();
  one_candidate["fidelity"]["auto"] = {{"time_step_factor", {0.2}}, {"domain", {"auto"}}};
  EXPECT_EQ(pointers(campaign_violations(one_candidate, {})), std::set<std::string>{"/fidelity/mode"});

  json fixed_with_auto = auto_campaign();
  fixed_with_auto["fidelity"] = {{"auto", {{"tolerance", 0.1}}}};
  EXPECT_EQ(pointers(campaign_violations(fixed_with_auto, {})), std::set<std::string>{"/fidelity/auto"});

  json too_many = auto_campaign();
  too_many["fidelity"]["auto"] = {{"locations", 5}};  // the campaign has 4
  EXPECT_EQ(pointers(campaign_violations(too_many, {})), std::set<std::string>{"/fidelity/auto/locations"});

  json oblong = auto_campaign();
  oblong["dimension"] = 3;
  oblong["medium"] = {{"length", 4}, {"width", 3}, {"seed", 1}};
  EXPECT_EQ(pointers(campaign_violations(oblong, {})), std::set<std::string>{"/fidelity/auto/domain"});

  json bad_value = auto_campaign();
  bad_value["fidelity"]["auto"] = {{"time_step_factor", {0.2, 1.5}}};
  EXPECT_EQ(pointers(campaign_violations(bad_value, {})), std::set<std::string>{"/fidelity/auto/time_step_factor/1"});

  // Fixed mode stays as it was: the same content hash as without the field.
  json plain = auto_campaign();
  plain.erase("fidelity");
  json fixed = plain;
  fixed["fidelity"] = {{"mode", "fixed"}};
  EXPECT_EQ(plan_campaign(plain, {}).hash, plan_campaign(fixed, {}).hash);
  EXPECT_NE(plan_campaign(plain, {}).hash, plan_campaign(auto_campaign(), {}).hash);
}

TEST(Pilot, ChoosesTheCheapestCandidateWithinToleranceOnEveryCase) {
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Pilot pilot = plan_pilot(plan, spec);
  const json choice = choose_fidelity(plan.normalized, pilot, answered(plan, pilot, kAnswer));
  // Accepted: (0.2, fixed) the reference, (0.3, fixed), (0.2, auto), (0.3, auto); refused:
  // (0.4, fixed) at 8 %, (0.4, auto) for its verdict. Cheapest accepted: 0.3 on the auto box.
  EXPECT_EQ(choice["basis"], "pilot") << choice.dump(1);
  EXPECT_EQ(choice["settings"], (json{{"time_step_factor", 0.3}, {"domain", "auto"}}));
  const json* over = candidate(choice, {{"time_step_factor", 0.4}, {"domain", "fixed"}});
  ASSERT_TRUE(over);
  EXPECT_FALSE((*over)["accepted"].get<bool>());
  ASSERT_EQ((*over)["cases"].size(), 4u);
  EXPECT_NEAR((*over)["cases"][0]["max_f_boul_error"].get<double>(), 0.08, 1e-12);
  const json* flipped = candidate(choice, {{"time_step_factor", 0.4}, {"domain", "auto"}});
  ASSERT_TRUE(flipped);
  EXPECT_FALSE((*flipped)["accepted"].get<bool>());
  EXPECT_EQ((*flipped)["reasons"].size(), 1u) << flipped->dump();  // one case, its verdict
  // Cost ratio: (100 / 0.3 rounded) x 41 over (100 / 0.2) x 101 particle-steps per run.
  const json* chosen = candidate(choice, choice["settings"]);
  EXPECT_NEAR((*chosen)["cost_ratio"].get<double>(), 333.0 * 41 / (500.0 * 101), 1e-9);

  // A tighter tolerance: 0.3 on the auto box (4 %) is out, 0.2 on it (1 %) is the cheapest left.
  json tight = spec;
  tight["fidelity"]["auto"] = {{"tolerance", 0.035}};
  const Plan tp = plan_campaign(tight, {});
  const Pilot tpl = plan_pilot(tp, tight);
  EXPECT_EQ(choose_fidelity(tp.normalized, tpl, answered(tp, tpl, kAnswer))["settings"],
            (json{{"time_step_factor", 0.2}, {"domain", "auto"}}));

  // Off by more than the tolerance on one case only is enough to refuse.
  Answer one_case = kAnswer;
  one_case.error = [](const json& s) {
    if (tsf(s) == 0.2 && !auto_domain(s)) return 0.0;
    return s["boulder"]["radius_rm"] == 1 && s["medium"]["thickness_rm"] == 8 ? 0.2 : 0.0;
  };
  one_case.flip = [](const json&) { return false; };
  const json c1 = choose_fidelity(plan.normalized, pilot, answered(plan, pilot, one_case));
  EXPECT_EQ(c1["candidate"], "reference");
  EXPECT_EQ(c1["settings"], (json{{"time_step_factor", 0.2}, {"domain", "fixed"}}));
}

// The knife edge at alpha_cri = 0: the reference's boulder is clear of every grain for a window
// (smallest window force 0), the cheaper candidates' touch at 2 % of W. Their case verdicts differ
// at alpha_cri 0 and 0.01 only: accepted with alpha_min's default 0.05, refused with 0.
TEST(Pilot, VerdictsBelowAlphaMinDoNotRefuseACandidate) {
  Answer edge;
  edge.error = [](const json&) { return 0.0; };
  auto edge_metrics = [](const json& scene) {
    const bool reference = tsf(scene) == 0.2 && !auto_domain(scene);
    return json{{"max_f_boul", 1.0e6}, {"t_prime", 0.02}, {"window_forces", {5.0, reference ? 0.0 : 0.2}}, {"weight", 10.0}};
  };
  auto answered_edge = [&](const Plan& plan, const Pilot& pilot) {
    std::vector<PilotStudy> studies = answered(plan, pilot, edge);
    for (PilotStudy& st : studies)
      for (auto& [hash, o] : st.outcomes) o.metrics = edge_metrics(st.plan.scenes.at(hash));
    return studies;
  };
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Pilot pilot = plan_pilot(plan, spec);
  const json choice = choose_fidelity(plan.normalized, pilot, answered_edge(plan, pilot));
  EXPECT_EQ(choice["alpha_range"], (json{0.05, 0.2}));
  EXPECT_EQ(choice["settings"], (json{{"time_step_factor", 0.4}, {"domain", "auto"}})) << choice.dump(1);
  const json* cheapest = candidate(choice, choice["settings"]);
  ASSERT_TRUE(cheapest);
  EXPECT_EQ((*cheapest)["cases"][0]["disagree_alphas"], (json{0.0, 0.01}));
  EXPECT_TRUE((*cheapest)["cases"][0]["verdicts_agree"].get<bool>());

  json strict = spec;
  strict["fidelity"]["auto"] = {{"alpha_min", 0}};
  const Plan sp = plan_campaign(strict, {});
  const Pilot spl = plan_pilot(sp, strict);
  const json c0 = choose_fidelity(sp.normalized, spl, answered_edge(sp, spl));
  EXPECT_EQ(c0["candidate"], "reference") << c0.dump(1);
  EXPECT_EQ(c0["alpha_range"], (json{0.0, 0.2}));

  // alpha_min above the campaign's own alpha_cri would leave its verdicts unchecked: refused there.
  json above = spec;
  above["fidelity"]["auto"] = {{"alpha_min", 0.25}};
  above["criteria"]["alpha_max"] = 0.3;
  EXPECT_EQ(pointers(campaign_violations(above, {})), std::set<std::string>{"/fidelity/auto/alpha_min"});
}

TEST(Pilot, AReferenceThatDidNotFinishRunsTheCampaignAtTheReference) {
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Pilot pilot = plan_pilot(plan, spec);
  std::vector<PilotStudy> studies = answered(plan, pilot, kAnswer);
  const common::StudyPlan& sp = studies[1].plan;
  common::RunOutcome failed;
  failed.code = "unstable";
  failed.message = "made up";
  studies[1].outcomes[sp.reference().scenes[0]] = failed;
  const json choice = choose_fidelity(plan.normalized, pilot, studies);
  EXPECT_EQ(choice["basis"], "reference");
  EXPECT_EQ(choice["settings"], (json{{"time_step_factor", 0.2}, {"domain", "fixed"}}));
  EXPECT_NE(choice["reason"].get<std::string>().find("did not finish"), std::string::npos);
}

TEST(Pilot, LocationsOutsideValidityAtTheReferenceAreComparedNowhere) {
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Pilot pilot = plan_pilot(plan, spec);
  std::vector<PilotStudy> studies = answered(plan, pilot, kAnswer);
  common::RunOutcome outside;
  outside.code = "outside_validity";
  outside.message = "made up: an overlap past the limit";
  // Case 0: its first location left the model at every fidelity; case 3 (R_b 2, H 10, where
  // (0.4, auto) flips a verdict): every location did.
  for (common::StudyVariant& v : studies[0].plan.variants) studies[0].outcomes[v.scenes[0]] = outside;
  for (const common::StudyVariant& v : studies[3].plan.variants)
    for (const std::string& h : v.scenes) studies[3].outcomes[h] = outside;
  const json choice = choose_fidelity(plan.normalized, pilot, studies);
  EXPECT_EQ(choice["basis"], "pilot") << choice.dump(1);
  // Without case 3's evidence, nothing refuses (0.4, auto), the cheapest.
  EXPECT_EQ(choice["settings"], (json{{"time_step_factor", 0.4}, {"domain", "auto"}}));
  const json& cases = choice["pilot_cases"];
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[0]["locations"], 2);
  EXPECT_EQ(cases[0]["outside_validity"], 1);
  EXPECT_EQ(cases[3]["used"], false);
  EXPECT_EQ(candidate(choice, choice["settings"])->at("cases").size(), 3u);  // the cases with evidence

  // No case with evidence: the reference.
  for (int s = 0; s < 3; ++s)
    for (const common::StudyVariant& v : studies[s].plan.variants)
      for (const std::string& h : v.scenes) studies[s].outcomes[h] = outside;
  const json none = choose_fidelity(plan.normalized, pilot, studies);
  EXPECT_EQ(none["basis"], "reference");
  EXPECT_EQ(none["settings"], (json{{"time_step_factor", 0.2}, {"domain", "fixed"}}));
}

TEST(Pilot, StoreRunsThePilotThenTheJobsAtTheChoiceOnce) {
  Store s(fresh_db("store"));
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Pilot pilot = plan_pilot(plan, spec);
  const Submitted sub = s.queue().submit_piloted(spec.dump(), plan, pilot_plans(pilot));
  ASSERT_TRUE(sub.created);
  auto row = s.campaign(sub.id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state(), "piloting");
  EXPECT_EQ(row->counts.total(), 0);
  ASSERT_EQ(row->pilots.size(), 4u);
  EXPECT_TRUE(row->fidelity.is_null());
  // Nothing to start while the pilot runs.
  EXPECT_TRUE(start_piloted_campaigns(s).empty());
  const int pilot_runs = answer_all(s);
  EXPECT_GT(pilot_runs, 0);
  EXPECT_EQ(start_piloted_campaigns(s), std::vector<std::string>{sub.id});
  EXPECT_TRUE(start_piloted_campaigns(s).empty());  // once
  row = s.campaign(sub.id);
  EXPECT_EQ(row->state(), "queued");
  EXPECT_EQ(row->fidelity["settings"], (json{{"time_step_factor", 0.3}, {"domain", "auto"}}));
  EXPECT_EQ(row->counts.queued, std::int64_t(plan.jobs()));
  // Every job runs at the choice, as an ordinary scene.
  for (const JobRow& j : s.jobs(sub.id, std::nullopt, false)) {
    const auto full = s.job(j.id);
    ASSERT_TRUE(full);
    EXPECT_EQ(full->scene["fidelity"]["time_step_factor"], 0.3);
    EXPECT_EQ(full->scene["fidelity"]["domain"], "auto");
    EXPECT_FALSE(full->scene["fidelity"].contains("mode"));
  }
  // An identical spec is the same campaign; another auto campaign on the same bounding cases
  // shares the pilot and starts at once, without a run.
  EXPECT_FALSE(s.queue().submit_piloted(spec.dump(), plan, pilot_plans(pilot)).created);
  json other = spec;
  other["grid"]["thickness_rm"] = {8, 10};
  const Plan op = plan_campaign(other, {});
  const Submitted second = s.queue().submit_piloted(other.dump(), op, pilot_plans(plan_pilot(op, other)));
  ASSERT_TRUE(second.created);
  EXPECT_EQ(s.campaign(second.id)->pilots, row->pilots);
  EXPECT_EQ(start_piloted_campaigns(s), std::vector<std::string>{second.id});
  EXPECT_EQ(s.campaign(second.id)->fidelity["settings"], row->fidelity["settings"]);
}

TEST(Pilot, CancelWhilePilotingStopsThePilotAndStartsNothing) {
  Store s(fresh_db("cancel"));
  const json spec = auto_campaign();
  const Plan plan = plan_campaign(spec, {});
  const Submitted sub = s.queue().submit_piloted(spec.dump(), plan, pilot_plans(plan_pilot(plan, spec)));
  const auto claimed = s.claim("w0", "", {}, now_seconds());
  ASSERT_TRUE(claimed);
  const auto running = s.cancel(sub.id);
  ASSERT_TRUE(running);
  EXPECT_EQ(*running, std::vector<std::string>{claimed->job});  // the pilot's running run, to stop
  const auto row = s.campaign(sub.id);
  EXPECT_EQ(row->state(), "cancelled");
  for (const std::string& id : row->pilots) EXPECT_EQ(s.campaign(id)->counts.queued, 0) << id;
  EXPECT_FALSE(s.claim("w0", "", {}, now_seconds()));
  EXPECT_TRUE(start_piloted_campaigns(s).empty());
  EXPECT_EQ(s.campaign(sub.id)->counts.total(), 0);
}
