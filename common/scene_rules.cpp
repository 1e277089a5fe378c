#include "common/scene_rules.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/grain_count.h"
#include "common/json_pointer.h"
#include "common/schemas.h"

namespace talus::common {

namespace {

using nlohmann::json;

// The scene's fields with the schema's defaults, and the pointers the schema refused.
class Fields {
 public:
  Fields(const json& scene, const std::vector<Violation>& refused)
      : doc_(with_defaults(scene, scene_schema().document())), refused_(refused) {}

  // The field, one of its parents or one of its children was refused.
  bool bad(const std::string& p) const {
    return std::any_of(refused_.begin(), refused_.end(), [&](const Violation& v) {
      return v.pointer.empty() || within(v.pointer, p) || within(p, v.pointer);
    });
  }
  bool usable(const std::string& p) const { return lookup(doc_, p) != nullptr && !bad(p); }
  double number(const std::string& p) const {
    const json* v = lookup(doc_, p);
    return v && v->is_number() ? v->get<double>() : 0.0;
  }

 private:
  json doc_;
  const std::vector<Violation>& refused_;
};

// What the analysis rules read of the rest of the scene.
struct Box {
  double length, width, height, boulder_radius, mean_radius, duration;  // width 0 in 2D
};

// analysis.energy_propagation (MODEL.md 5.6), when given: frames within the duration, and no
// more table rows (frames x parts, a row of a dozen numbers as a series row) than a series may
// have. The parts: two per crown of h, enough to reach from the impact point (on the surface,
// about H) to the box's farthest corner up to the boulder's top, at most
// sqrt(L^2 + W^2 + (H + 2 R_b)^2).
template <class Ok, class Add>
void energy_propagation_rules(const Fields& f, const Ok& ok, const Add& add, const Box& box,
                              std::initializer_list<std::string> box_inputs) {
  const std::string I = "/analysis/energy_propagation/interval", C = "/analysis/energy_propagation/crown_thickness_rm",
                    T = "/run/duration";
  if (!f.usable(I)) return;
  const auto n = short_number;
  const double interval = f.number(I), frames = box.duration / interval;
  if (!ok({I, T})) return;
  if (!(interval <= box.duration)) {
    add(I, "the energy propagation interval " + n(interval) + " s must not exceed the duration " +
               n(box.duration) + " s");
    return;
  }
  if (!ok({C}) || !ok(box_inputs)) return;
  const double h = f.number(C) * box.mean_radius, up = box.height + 2 * box.boulder_radius;
  const double reach = std::sqrt(box.length * box.length + box.width * box.width + up * up);
  const double parts = 2 * std::ceil(reach / h);
  if (!(frames * parts <= kMaxSeriesRows))
    add(I, "the energy propagation would have about " + n(frames) + " frames x " + n(parts) +
               " parts (crowns of " + n(h) + " m to " + n(reach) + " m) = " + n(frames * parts) +
               " rows, more than the limit of " + n(kMaxSeriesRows) +
               ": make the interval longer or the crowns thicker");
}

// analysis.force_chains (MODEL.md 5.7), when given: frames within the duration and, as each
// frame lists its chains' grains, frames x grains at most kMaxChainGrainFrames; dt_b a whole
// number of intervals within the duration.
template <class Ok, class Add>
void force_chain_rules(const Fields& f, const Ok& ok, const Add& add, double duration, double grains,
                       bool grains_known) {
  const std::string I = "/analysis/force_chains/interval", B = "/analysis/force_chains/dt_b",
                    T = "/run/duration";
  if (!f.usable(I)) return;
  const auto n = short_number;
  const double interval = f.number(I), frames = duration / interval;
  if (!ok({I, T})) return;
  if (!(interval <= duration)) {
    add(I, "the force chain interval " + n(interval) + " s must not exceed the duration " + n(duration) + " s");
    return;
  }
  if (grains_known && !(frames * grains <= kMaxChainGrainFrames))
    add(I, "the force chains would have about " + n(frames) + " frames x " + n(grains) + " grains = " +
               n(frames * grains) + ", more than the limit of " + n(kMaxChainGrainFrames) +
               " (each frame lists its chains' grains): make the interval longer");
  if (!ok({B})) return;
  const double dt_b = f.number(B), m = dt_b / interval;
  if (!(dt_b <= duration))
    add(B, "the buckling interval dt_b " + n(dt_b) + " s must not exceed the duration " + n(duration) + " s");
  else if (!(m >= 1 - 1e-9 && std::abs(m - std::round(m)) <= 1e-6 * m))
    add(B, "the buckling interval dt_b " + n(dt_b) + " s must be a whole number of force chain intervals (" +
               n(interval) + " s)");
}

// analysis.frames, when given: frames within the duration, frames x grains at most kMaxFrameGrains.
template <class Ok, class Add>
void frame_rules(const Fields& f, const Ok& ok, const Add& add, double duration, double grains, bool grains_known) {
  const std::string I = "/analysis/frames/interval";
  if (!f.usable(I) || !ok({I, "/run/duration"})) return;
  const auto n = short_number;
  const double interval = f.number(I), frames = duration / interval;
  if (!(interval <= duration))
    add(I, "the frame interval " + n(interval) + " s must not exceed the duration " + n(duration) + " s");
  else if (grains_known && !(frames * grains <= kMaxFrameGrains))
    add(I, "the frames would hold about " + n(frames) + " frames x " + n(grains) + " grains = " + n(frames * grains) +
               " bodies, more than the limit of " + n(kMaxFrameGrains) + " (some 180 bytes each): make the "
               "interval longer");
}

}  // namespace

std::vector<Violation> scene_violations(const json& scene) {
  std::vector<Violation> out = scene_schema().validate(scene);
  if (!scene.is_object()) return out;
  const std::vector<Violation> refused = out;  // the checks below add to out, not to this
  const Fields f(scene, refused);
  auto ok = [&](std::initializer_list<std::string> inputs) {
    return std::none_of(inputs.begin(), inputs.end(), [&](const std::string& p) { return f.bad(p); });
  };
  const auto kind_field = lookup(scene, "/kind");
  const std::string kind = kind_field && kind_field->is_string() ? kind_field->get<std::string>() : "impact";
  const std::string R = "/medium/mean_radius", S = "/medium/radius_spread", L = "/medium/length",
                    W = "/medium/width", D = "/dimension";
  const bool three = f.number(D) != 2;
  const double rm = f.number(R), s = f.number(S), length = f.number(L), width = f.number(W);
  const double dmax = 2 * rm * (1 + s);
  const bool h_rm = f.usable("/medium/thickness_rm");
  const std::string Hp = h_rm ? "/medium/thickness_rm" : "/medium/thickness";
  const double H = h_rm ? f.number(Hp) * rm : f.number(Hp);
  const bool rb_rm = f.usable("/boulder/radius_rm");
  const std::string Rb = rb_rm ? "/boulder/radius_rm" : "/boulder/radius";
  const double rb = rb_rm ? f.number(Rb) * rm : f.number(Rb);
  auto add = [&](const std::string& pointer, const std::string& message) { out.push_back({pointer, message}); };
  const auto n = short_number;

  if (kind == "impact" || kind == "deposition") {
    if (ok({Hp, R, S}) && !(H > dmax))
      add(Hp, "the layer thickness H = " + n(H) + " m must exceed one grain diameter 2 R_m (1 + s) = " +
                  n(dmax) + " m");
    if (ok({L, R, S}) && !(length > 2 * dmax))
      add(L, "the box length L = " + n(length) + " m must hold at least two grain diameters (2 x " +
                 n(dmax) + " m)");
    if (three && ok({W, R, S, D}) && !(width > 2 * dmax))
      add(W, "the box width W = " + n(width) + " m must hold at least two grain diameters (2 x " +
                 n(dmax) + " m)");
    if (ok({L, W, Hp, R, S, D})) {
      const double grains = estimated_grains(three ? 3 : 2, length, width, H, rm, s);
      if (!(grains <= kMaxGrains))
        add("/medium", "about " + n(grains) + " grains (" +
                           (three ? "0.6 L W H / (4/3 pi E[r^3])" : "0.8 L H / (pi E[r^2])") +
                           "), more than the limit of " + n(kMaxGrains) +
                           ": make the box or the layer smaller, or the grains larger");
    }
  }
  if (kind == "impact") {
    const bool rb_ok = rb_rm ? ok({Rb, R}) : ok({Rb});
    if (rb_ok && ok({L, W, D})) {
      const double span = three ? std::min(length, width) : length;
      if (!(2 * rb < span))
        add(Rb, "the boulder (diameter 2 R_b = " + n(2 * rb) + " m) does not fit in the box (" +
                    (three ? "min(L, W)" : "L") + " = " + n(span) + " m)");
    }
    auto inside = [&](const std::string& p, double extent, const std::string& extent_ptr, const char* name) {
      if (!f.usable(p) || !rb_ok || f.bad(extent_ptr)) return;
      const double v = f.number(p);
      if (!(v >= rb && v <= extent - rb))
        add(p, "the impact location " + n(v) + " m must keep the boulder inside the box: R_b <= value <= " +
                   name + " - R_b, i.e. [" + n(rb) + ", " + n(extent - rb) + "] m");
    };
    inside("/boulder/x", length, L, "L");
    if (three) inside("/boulder/y", width, W, "W");
    const double alpha_cri = f.number("/criteria/alpha_cri"), alpha_max = f.number("/criteria/alpha_max");
    if (ok({"/criteria/alpha_cri", "/criteria/alpha_max"}) && !(alpha_max >= alpha_cri))
      add("/criteria/alpha_max", "the largest alpha_cri of interest " + n(alpha_max) +
                                     " must be at least the scene's own alpha_cri " + n(alpha_cri));
    const double interval = f.number("/run/series_interval"), duration = f.number("/run/duration");
    if (ok({"/run/series_interval", "/run/duration"}) && !(interval <= duration))
      add("/run/series_interval", "the series interval " + n(interval) + " s must not exceed the duration " +
                                      n(duration) + " s");
    if (ok({"/run/series_interval", "/run/duration"}) && !(duration / interval <= kMaxSeriesRows))
      add("/run/series_interval", "the series would have " + n(duration / interval) + " rows (duration " +
                                      n(duration) + " s / interval " + n(interval) + " s), more than the limit of " +
                                      n(kMaxSeriesRows) + ": make the interval longer");
    energy_propagation_rules(f, ok, add, {length, three ? width : 0.0, H, rb, rm, duration},
                             {L, W, D, R, Hp, Rb});
    const double grains = estimated_grains(three ? 3 : 2, length, width, H, rm, s);
    const bool grains_known = ok({L, W, Hp, R, S, D});
    force_chain_rules(f, ok, add, duration, grains, grains_known);
    frame_rules(f, ok, add, duration, grains, grains_known);
  }
  if (kind == "triaxial") {
    const std::string E = "/triaxial/max_axial_strain", I = "/triaxial/series_strain";
    const double strain = f.number(E), every = f.number(I);
    if (ok({E, I}) && !(every <= strain))
      add(I, "the series' axial strain step " + n(every) + " must not exceed max_axial_strain " + n(strain));
    if (ok({E, I}) && !(strain / every <= kMaxSeriesRows))
      add(I, "the series would have " + n(strain / every) + " rows (max_axial_strain / series_strain), more than the limit of " +
                 n(kMaxSeriesRows) + ": make the step longer");
  }
  return out;
}

}  // namespace talus::common
