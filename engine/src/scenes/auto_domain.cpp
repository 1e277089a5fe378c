// The automatic lateral extent of an impact (auto_domain.h): first guess, crop, box loop.
#include "scenes/auto_domain.h"

#include <algorithm>
#include <cmath>

#include "common/domain_guess.h"
#include "contact/stiffness.h"

namespace talus {

namespace {

// The first box side (common/domain_guess.h), k_n from this contact law.
double first_guess(const ImpactSpec& spec) {
  const Medium& m = spec.medium;
  const double R = spec.boulder.radius;
  common::BoxGuess g;
  g.normal_modulus = spec.contact.normal_modulus;
  g.grain_density = m.density;
  g.mean_radius = m.mean_radius;
  g.boulder_radius = R;
  g.boulder_density = spec.boulder.density;
  g.kn = pair_constants(spec.contact, m.mean_radius, spec.contact, R).kn;
  g.margin = spec.domain_margin;
  return common::first_box_side(g);
}

// The side a run that failed the lateral check calls for: margin x H T_imp / t_a, and at least
// kGrowth times the side it ran on.
double next_side(double L, const ImpactResult& r, double margin) {
  const ImpactMetrics& m = r.metrics;
  double need = kGrowth * L;
  if (m.wave_arrival > 0 && m.impact_duration > 0)
    need = std::max(need, margin * r.sample_info.height * m.impact_duration / m.wave_arrival);
  return need;
}

// [m] the width of a crop's fixed band along each wall (common/domain_guess.h).
double fixed_band(const Medium& m) { return common::kFixedBandRadii * m.max_radius(); }

}  // namespace

Sample crop(const Sample& s, double cx, double cy, double L) {
  Sample c = s;
  c.x.clear();
  c.r.clear();
  c.fixed.clear();
  const bool planar = s.medium.dimension == 2;
  const double band = fixed_band(s.medium), side = L + 2 * band;
  const double x0 = cx - side / 2, y0 = planar ? 0.0 : cy - side / 2;
  const auto within = [&](const Vec3& p, double r, double lo, double width) {
    const bool x = p.x() - r >= x0 + lo && p.x() + r <= x0 + lo + width;
    return x && (planar || (p.y() - r >= y0 + lo && p.y() + r <= y0 + lo + width));
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& p = s.x[i];
    const double r = s.r[i];
    if (!within(p, r, 0, side)) continue;  // beyond the walls, or cut by them
    c.x.push_back(p - Vec3(x0, y0, 0));
    c.r.push_back(r);
    c.fixed.push_back(within(p, r, band, L) ? 0 : 1);
  }
  c.medium.length = side;
  if (!planar) c.medium.width = side;
  c.fixed_band = band;
  return c;
}

ImpactResult run_in_auto_domain(const ImpactSpec& spec, const Sample& sample, const ImpactInBox& run) {
  const Medium& m = spec.medium;
  const bool planar = m.dimension == 2;
  const double full = planar ? m.length : std::min(m.length, m.width);
  const double cx = spec.boulder.x >= 0 ? spec.boulder.x : m.length / 2;
  const double cy = planar ? 0.0 : (spec.boulder.y >= 0 ? spec.boulder.y : m.width / 2);
  // Room for a box centred on the location inside the sample.
  const double room =
      2 * std::min({cx, m.length - cx, planar ? full : cy, planar ? full : m.width - cy});
  double L = first_guess(spec);
  std::vector<DomainBox> boxes;
  for (int attempt = 1;; ++attempt) {
    const double side = L + 2 * fixed_band(m);  // the free region and its fixed bands
    const bool whole = side >= room;
    ImpactSpec local = spec;
    if (!whole) {
      local.boulder.x = side / 2;
      local.boulder.y = planar ? -1 : side / 2;
    }
    ImpactResult r = whole ? run(spec, sample) : run(local, crop(sample, cx, cy, L));
    r.auto_domain = true;
    r.domain_attempts = attempt;
    const ImpactMetrics& mt = r.metrics;
    boxes.push_back({r.length, r.grains, mt.lateral_ok, mt.wave_arrival, mt.impact_duration, mt.energy_drift});
    if (whole || mt.lateral_ok) {
      r.domain_boxes = std::move(boxes);
      return r;
    }
    L = next_side(L, r, spec.domain_margin);
  }
}

}  // namespace talus
