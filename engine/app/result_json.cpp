// Results as JSON (result_json.h).
#include "result_json.h"

#include <cmath>

#include "common/json_schema.h"
#include "common/metrics.h"
#include "common/mohr_coulomb.h"
#include "common/series.h"
#include "common/triaxial.h"
#include "common/validity.h"

namespace talus::app {

using nlohmann::json;

json metrics_json(const ImpactMetrics& m) {
  json undefined = json::object();
  for (const auto& [name, why] : m.undefined) undefined[name] = why;
  json out = {{"max_f_boul", m.max_f_boul},
          {"t_max_f_boul", m.t_max_f_boul},
          {"t_first_contact", m.t_first_contact},
          {"impact_duration", m.impact_duration},
          {"rebound_velocity", m.rebound_velocity},
          {"max_penetration", m.max_penetration},
          {common::kFinalPenetration, m.final_penetration ? json(*m.final_penetration) : json(nullptr)},
          {"max_df_bott", m.max_df_bott},
          {"amplification", m.amplification},
          {"wave_arrival", m.wave_arrival},
          {"wave_speed", m.wave_speed},
          {"lateral_ok", m.lateral_ok},
          {"energy_drift", m.energy_drift},
          {"impulse_error", m.impulse_error},
          {"t_prime", m.t_prime},
          {"window_forces", m.window_forces},
          {"weight", m.weight},
          {"bounced", m.bounced},
          {"r_n", m.r_n},
          {"r_t", m.r_t},
          {"r_v", m.r_v},
          {"r_e", m.r_e},
          {common::kUndefinedReasons, undefined},
          {"validity", common::validity_json(m.validity)}};
  return common::undefined_as_null(std::move(out));  // a kUndefined time or speed: null, and why
}

json quality_json(const BedQuality& q) {
  json profile = json::array();
  for (const BedSlice& s : q.profile)
    profile.push_back({{"z_lo", s.z_lo}, {"z_hi", s.z_hi}, {"porosity", s.porosity},
                       {"coordination", s.coordination}, {"grains", s.grains}});
  const BedSurface& f = q.surface;
  return {{"slice", q.slice},
          {"profile", profile},
          {"top_porosity", q.top_porosity},
          {"top_layer", {q.top_lo, q.top_hi}},
          {"interior_porosity", q.interior_porosity},
          {"surface",
           {{"area", {f.x0, f.x1, f.y0, f.y1}}, {"columns", f.columns}, {"mean", f.mean}, {"min", f.min},
            {"max", f.max}, {"roughness", f.roughness}}},
          {"contacts", q.contacts},
          {"floating", q.floating},
          {"floating_fraction", q.floating_fraction}};
}

json sample_json(const Sample& s, bool reused) {
  json j = {{"method", method_name(s.method)},  {"target", s.target},
            {"height", s.height},               {"height_deviation", s.height - s.target},
            {"porosity", s.porosity},           {"bulk_density", s.bulk_density},
            {"coordination", s.coordination},   {"settle_time", s.settle_time},
            {"steps", s.steps},                 {"criterion", s.criterion},
            {"reused", reused},                 {"quality", quality_json(s.quality)}};
  if (s.size() > 0) j["grains"] = s.size();  // positions may have been dropped
  return j;
}

json run_info_json(const ImpactResult& r) {
  json boxes = json::array();
  // A box's t_a and T_imp are metrics of its run: null with the reason as the run's own are.
  for (const DomainBox& b : r.domain_boxes)
    boxes.push_back(common::undefined_as_null({{"side", b.side},
                                               {"grains", b.grains},
                                               {"lateral_ok", b.lateral_ok},
                                               {"wave_arrival", b.wave_arrival},
                                               {"impact_duration", b.impact_duration},
                                               {"energy_drift", b.energy_drift}}));
  return {{"dt", r.dt},
          {"time_step_factor", r.time_step_factor},
          {"simulated", r.simulated},
          {"wall", r.wall},
          {"particle_steps_per_s", r.particle_steps_per_s},
          {"steps", r.steps},
          {"list_rebuilds", r.list_rebuilds},
          {"grains", r.grains},
          {"length", r.length},
          {"width", r.width},
          {"early_stopped", r.early_stopped},
          {"early_stop_rule", r.early_stop_rule},
          {"auto_domain", r.auto_domain},
          {"domain_attempts", r.domain_attempts},
          {"domain_boxes", boxes},
          {"sample", sample_json(r.sample_info, r.sample_reused)}};
}

namespace {

json energy_propagation_json(const EnergyPropagation& ep) {
  json parts = json::array();
  for (const CrownPart& p : ep.parts)
    parts.push_back({{"crown", p.crown}, {"part", side_name(p.side)}, {"r_in", p.r_in},
                     {"r_out", std::isfinite(p.r_out) ? json(p.r_out) : json(nullptr)}, {"too_small", p.too_small}});
  json frames = json::array();
  for (const EnergyFrame& f : ep.frames) {
    json values = json::array();
    for (const Energy& e : f.parts)
      values.push_back({e.ek, e.ekb, e.es, e.emgh, e.eds, e.edb, e.edt, e.grains, e.contacts, e.sliding, e.rolling,
                        e.coordination});
    frames.push_back({{"t", f.t}, {"values", std::move(values)}});
  }
  const Vec3& p = ep.impact_point;
  return {{"impact_point", {p.x(), p.y(), p.z()}},
          {"crown_thickness", ep.crown_thickness},
          {"cone_half_angle_deg", ep.cone_half_angle_deg},
          {"interval", ep.interval},
          {"parts", std::move(parts)},
          {"columns", kEnergyPropagationColumns},
          {"frames", std::move(frames)}};
}

json optional_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// A centre to 10 micrometres (a thousandth of the smallest grain radius of the model's range):
// the paths are for pictures, and the digits beyond would double the output.
json centre_json(const Vec3& x) {
  auto r = [](double v) { return std::round(v * 1e5) / 1e5; };
  return {r(x.x()), r(x.y()), r(x.z())};
}

json force_chains_json(const ForceChains& fc) {
  json frames = json::array();
  for (const ForceChainFrame& f : fc.frames) {
    json chains = json::array();
    for (const FrameChain& c : f.chains) {
      json path = json::array();
      for (const Vec3& x : c.path) path.push_back(centre_json(x));
      chains.push_back({{"id", c.id}, {"age", c.age}, {"grains", c.grains}, {"path", std::move(path)}});
    }
    frames.push_back({{"t", f.t},
                      {"values", {f.mean_s1, f.stressed, f.chains.size(), f.chain_grains, f.mean_length, f.mean_age,
                                  optional_json(f.cone_fraction), f.cone_chains, optional_json(f.cone_spacing),
                                  f.buckling ? json(*f.buckling) : json(nullptr)}},
                      {"chains", std::move(chains)}});
  }
  json lives = json::array();
  for (const ChainLife& l : fc.chains)
    lives.push_back({{"id", l.id}, {"born", l.born}, {"last_seen", l.last_seen}, {"life_span", l.life_span()},
                     {"frames", l.frames}, {"longest", l.longest}, {"alive_at_end", l.alive}});
  json buckling = json::array();
  for (const Buckling& b : fc.buckling)
    buckling.push_back({{"t", b.t}, {"chain", b.segment.chain}, {"grains", b.segment.grains},
                        {"angle_deg", b.segment.angle_deg}, {"change_deg", b.change_deg}});
  const Vec3& p = fc.cone.apex;
  return {{"interval", fc.spec.interval},
          {"theta_c_deg", fc.spec.theta_c_deg},
          {"theta_b_deg", fc.spec.theta_b_deg},
          {"dt_b", fc.spec.interval * fc.buckling_frames},
          {"cone", {{"apex", {p.x(), p.y(), p.z()}}, {"height", fc.cone.height}, {"measure", fc.cone.measure()}}},
          {"columns", kForceChainColumns},
          {"frames", std::move(frames)},
          {"chains", std::move(lives)},
          {"buckling", std::move(buckling)}};
}

json frames_json(const FramesWritten& f) {
  json files = json::array();
  for (const FrameFile& x : f.files) files.push_back({{"t", x.t}, {"file", x.file}, {"bytes", x.bytes}});
  return {{"interval", f.interval},
          {"pvd", f.pvd.empty() ? json(nullptr) : json(f.pvd)},
          {"files", std::move(files)},
          {"bodies", f.bodies},
          {"reason", f.reason.empty() ? json(nullptr) : json(f.reason)}};
}

}  // namespace

json analysis_json(const AnalysisResult& a) {
  json out = nullptr;
  if (a.energy_propagation) out["energy_propagation"] = energy_propagation_json(*a.energy_propagation);
  if (a.force_chains) out["force_chains"] = force_chains_json(*a.force_chains);
  if (a.frames) out["frames"] = frames_json(*a.frames);
  return out;
}

json collision_json(const CollisionResult& c) {
  return {{"measured", c.measured}, {"analytic", c.analytic}, {"rebound_ratio", c.rebound_ratio}};
}

namespace {

namespace tx = common::triaxial;

std::vector<std::vector<double>> triaxial_table(const TriaxialResult& r) {
  std::vector<std::vector<double>> rows;
  rows.reserve(r.rows.size());
  for (const TriaxialRow& w : r.rows)
    rows.push_back({w.t, w.axial_strain, w.q, w.volumetric_strain, w.sigma_1, w.sigma_3, w.coordination,
                    w.inertial_number, w.porosity});
  return rows;
}

}  // namespace

json triaxial_metrics_json(const TriaxialSpec& spec, const TriaxialResult& r) {
  json m = {{"confining_pressure", spec.confining_pressure},
            {"grains", spec.grains},
            {"dimension", spec.medium.dimension},
            {tx::kCompactedPorosity, r.compaction.porosity},
            {"compaction",
             {{"mean_stress", r.compaction.mean_stress},
              {"stress_error", r.compaction.stress_error},
              {"time", r.compaction.time},
              {"steps", r.compaction.steps},
              {"radius_scale", r.compaction.radius_scale}}},
            {tx::kMaxInertial, r.max_inertial_number},
            {tx::kSigma3Deviation, r.sigma3_max_deviation}};
  json undefined = json::object();
  const TriaxialPeak peak = triaxial_peak(r.rows);
  if (r.rows.empty()) {
    for (const char* name : {tx::kPeakQ, tx::kPeakAxialStrain, tx::kPeakSigma1, tx::kPeakSigma3, tx::kPeakFriction,
                             tx::kFinalQ, tx::kFinalFriction}) {
      m[name] = nullptr;
      undefined[name] = "the shear recorded no row";
    }
  } else {
    const TriaxialRow& p = r.rows[peak.row];
    const TriaxialRow& last = r.rows.back();
    m[tx::kPeakQ] = p.q;
    m[tx::kPeakAxialStrain] = p.axial_strain;
    m[tx::kPeakSigma1] = p.sigma_1;
    m[tx::kPeakSigma3] = p.sigma_3;
    m[tx::kPeakFriction] = peak.friction_deg;
    m[tx::kFinalQ] = last.q;
    m[tx::kFinalFriction] = common::friction_angle_deg(last.sigma_1, last.sigma_3).value_or(0);
  }
  if (peak.dilatancy_deg) {
    m[tx::kDilatancy] = *peak.dilatancy_deg;
    m[tx::kDilatancyStrain] = peak.dilatancy_axial_strain;
  } else {
    m[tx::kDilatancy] = m[tx::kDilatancyStrain] = nullptr;
    undefined[tx::kDilatancy] = undefined[tx::kDilatancyStrain] =
        "fewer rows than the slope window of " + common::short_number(kDilatancyWindow) + " axial strain";
  }
  if (r.young_modulus) {
    m[tx::kYoungModulus] = *r.young_modulus;
  } else {
    m[tx::kYoungModulus] = nullptr;
    undefined[tx::kYoungModulus] = r.young_modulus_reason;
  }
  std::vector<common::ValidityFlag> flags;
  if (!(r.max_inertial_number < tx::kMaxInertialNumber))
    flags.push_back({tx::kQuasiStatic, "inertial number reached " + common::short_number(r.max_inertial_number) + " (limit " +
                                           common::short_number(tx::kMaxInertialNumber) + "): lower strain_rate"});
  if (r.sigma3_max_deviation > tx::kConfinementTolerance)
    flags.push_back({tx::kConfinement, "the lateral stress strayed " + common::short_number(100 * r.sigma3_max_deviation) +
                                           " % from sigma_3 (limit " + common::short_number(100 * tx::kConfinementTolerance) +
                                           " %)"});
  m["validity"] = common::validity_json(flags);
  m[common::kUndefinedReasons] = undefined;
  return m;
}

json triaxial_series_json(const TriaxialResult& r) { return common::table_json(tx::series_columns(), triaxial_table(r)); }

std::string triaxial_series_csv(const TriaxialResult& r) { return common::table_csv(tx::series_columns(), triaxial_table(r)); }

json triaxial_run_json(const TriaxialSpec& spec, const TriaxialResult& r) {
  return {{"wall", r.wall},
          {"steps", r.steps},
          {"grains", spec.grains},
          {"dt", r.dt},
          {"time_step_factor", spec.time_step_factor},
          {"threads", r.threads},
          {"particle_steps", r.particle_steps},
          {"particle_steps_per_s", r.wall > 0 ? r.particle_steps / r.wall : 0},
          {"time", r.time}};
}

}  // namespace talus::app
