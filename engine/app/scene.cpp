// Scene JSON to ImpactSpec (scene.h), after the shared checks.
#include "scene.h"

#include "common/json_pointer.h"
#include "common/scene_rules.h"

namespace talus::app {

using nlohmann::json;

const char* kind_name(SceneKind kind) {
  switch (kind) {
    case SceneKind::impact: return "impact";
    case SceneKind::deposition: return "deposition";
    case SceneKind::collision: return "collision";
    case SceneKind::triaxial: return "triaxial";
  }
  return "impact";
}

namespace {

// Reads the fields of a valid scene; a field that is missing keeps the engine's default.
class Fields {
 public:
  explicit Fields(const json& doc) : doc_(doc) {}
  bool usable(const std::string& p) const { return common::lookup(doc_, p) != nullptr; }

  template <class T>
  T get(const std::string& p, T fallback) const {
    const json* v = common::lookup(doc_, p);
    return v ? v->get<T>() : fallback;
  }

 private:
  const json& doc_;
};

Scene map_scene(const Fields& f) {
  Scene sc;
  ImpactSpec& s = sc.spec;
  const std::string kind = f.get<std::string>("/kind", "impact");
  sc.kind = kind == "deposition"  ? SceneKind::deposition
            : kind == "collision" ? SceneKind::collision
            : kind == "triaxial"  ? SceneKind::triaxial
                                  : SceneKind::impact;
  sc.name = f.get<std::string>("/name", "");

  Medium& m = s.medium;
  m.dimension = f.get<int>("/dimension", m.dimension);
  m.mean_radius = f.get<double>("/medium/mean_radius", m.mean_radius);
  m.radius_spread = f.get<double>("/medium/radius_spread", m.radius_spread);
  m.length = f.get<double>("/medium/length", m.length);
  m.width = f.get<double>("/medium/width", m.width);
  m.density = f.get<double>("/medium/density", m.density);
  m.seed = f.get<std::uint64_t>("/medium/seed", m.seed);

  DepositionOptions& d = s.deposition;
  if (f.usable("/medium/thickness_rm")) {
    d.thickness = f.get<double>("/medium/thickness_rm", 0) * m.mean_radius;
  } else {
    d.thickness = f.get<double>("/medium/thickness", d.thickness);
  }
  d.damping = f.get<double>("/deposition/damping", d.damping);
  d.settle_ratio = f.get<double>("/deposition/settle_ratio", d.settle_ratio);
  d.max_time = f.get<double>("/deposition/max_time", d.max_time);
  d.friction_deg = f.get<double>("/deposition/friction_deg", d.friction_deg);
  // The schema allows "cut" and "count" only.
  if (f.get<std::string>("/deposition/method", method_name(d.method)) == method_name(DepositionMethod::count))
    d.method = DepositionMethod::count;
  // The deposition's own step, not fidelity.time_step_factor: a sample is shared by impacts of
  // any fidelity.
  d.time_step_factor = f.get<double>("/deposition/time_step_factor", d.time_step_factor);

  Material& c = s.contact;
  c.density = m.density;
  c.normal_modulus = f.get<double>("/contact/normal_modulus", c.normal_modulus);
  c.stiffness_ratio = f.get<double>("/contact/stiffness_ratio", c.stiffness_ratio);
  c.friction_deg = f.get<double>("/contact/friction_deg", c.friction_deg);
  c.rolling_stiffness = f.get<double>("/contact/rolling_stiffness", c.rolling_stiffness);
  c.rolling_limit = f.get<double>("/contact/rolling_limit", c.rolling_limit);

  BoulderSpec& b = s.boulder;
  if (f.usable("/boulder/radius_rm")) {
    b.radius = f.get<double>("/boulder/radius_rm", 0) * m.mean_radius;
  } else {
    b.radius = f.get<double>("/boulder/radius", b.radius);
  }
  b.density = f.get<double>("/boulder/density", b.density);
  b.speed = f.get<double>("/boulder/speed", b.speed);
  b.incidence_deg = f.get<double>("/boulder/incidence_deg", b.incidence_deg);
  if (f.usable("/boulder/spin")) {
    const auto spin = f.get<std::vector<double>>("/boulder/spin", {0, 0, 0});
    if (spin.size() == 3) b.spin = Vec3(spin[0], spin[1], spin[2]);
  }
  b.x = f.get<double>("/boulder/x", b.x);
  b.y = f.get<double>("/boulder/y", b.y);

  s.duration = f.get<double>("/run/duration", s.duration);
  s.series_interval = f.get<double>("/run/series_interval", s.series_interval);
  s.threads = f.get<int>("/run/threads", s.threads);
  d.threads = s.threads;

  s.alpha_cri = f.get<double>("/criteria/alpha_cri", s.alpha_cri);
  s.alpha_max = f.get<double>("/criteria/alpha_max", s.alpha_max);
  s.window = f.get<double>("/criteria/window", s.window);

  s.time_step_factor = f.get<double>("/fidelity/time_step_factor", s.time_step_factor);
  s.early_stop = f.get<bool>("/fidelity/early_stop", s.early_stop);
  s.auto_domain = f.get<std::string>("/fidelity/domain", s.auto_domain ? "auto" : "fixed") == "auto";
  s.domain_margin = f.get<double>("/fidelity/domain_margin", s.domain_margin);
  s.energy_tolerance = f.get<double>("/fidelity/energy_tolerance", s.energy_tolerance);

  // Analyses: each runs when its object is given (left out: none).
  if (f.usable("/analysis/energy_propagation")) {
    EnergyPropagationSpec& e = s.analysis.energy_propagation.emplace();
    const std::string at = "/analysis/energy_propagation/";
    e.crown_thickness_rm = f.get<double>(at + "crown_thickness_rm", e.crown_thickness_rm);
    e.cone_half_angle_deg = f.get<double>(at + "cone_half_angle_deg", e.cone_half_angle_deg);
    e.interval = f.get<double>(at + "interval", e.interval);
  }
  if (f.usable("/analysis/force_chains")) {
    ForceChainSpec& c = s.analysis.force_chains.emplace();
    const std::string at = "/analysis/force_chains/";
    c.interval = f.get<double>(at + "interval", c.interval);
    c.theta_c_deg = f.get<double>(at + "theta_c_deg", c.theta_c_deg);
    c.theta_b_deg = f.get<double>(at + "theta_b_deg", c.theta_b_deg);
    c.dt_b = f.get<double>(at + "dt_b", c.dt_b);
  }
  if (f.usable("/analysis/frames")) {
    FrameSpec& fr = s.analysis.frames.emplace();
    fr.interval = f.get<double>("/analysis/frames/interval", fr.interval);
  }

  TriaxialSpec& tx = sc.triaxial;
  tx.medium = s.medium;
  tx.contact = s.contact;
  tx.time_step_factor = s.time_step_factor;
  tx.threads = s.threads;
  const std::string at = "/triaxial/";
  tx.grains = f.get<int>(at + "grains", tx.grains);
  tx.confining_pressure = f.get<double>(at + "confining_pressure", tx.confining_pressure);
  tx.strain_rate = f.get<double>(at + "strain_rate", tx.strain_rate);
  tx.max_axial_strain = f.get<double>(at + "max_axial_strain", tx.max_axial_strain);
  tx.damping = f.get<double>(at + "damping", tx.damping);
  tx.compaction_tolerance = f.get<double>(at + "compaction_tolerance", tx.compaction_tolerance);
  tx.series_strain = f.get<double>(at + "series_strain", tx.series_strain);
  return sc;
}

}  // namespace

Scene parse_scene(const json& scene) {
  std::vector<Violation> v = common::scene_violations(scene);
  if (!v.empty()) throw InvalidScene(std::move(v));
  return map_scene(Fields(scene));
}

}  // namespace talus::app
