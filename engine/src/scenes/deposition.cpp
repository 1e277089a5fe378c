// Sample preparation (deposition.h): cloud, settling, top-up, cut, and the sample's measures.
#include "scenes/deposition.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "common/grain_count.h"
#include "energy.h"
#include "world.h"

namespace talus {

namespace {

// The cloud's lattice spacing, in r_max: each grain is jittered within its own cell, so the
// cloud starts with no overlap whatever the radii, and 2.5 % of room between the largest ones.
constexpr double kCloudSpacing = 2.05;
// The first cloud holds the grains of a layer this much thicker than H, plus one grain diameter
// (kExtraDiameters), so that the cut, not the estimate of grains per height, decides H.
constexpr double kOverfill = 1.1;
constexpr double kExtraDiameters = 1;
// A top-up cloud holds the grains of the missing height times this, plus one grain diameter: a
// margin on the estimate of grains per height, since each further top-up costs a settling phase.
constexpr double kTopUpOverfill = 1.2;
// Top-up rounds before giving up (each settles a whole phase; one is the usual).
constexpr int kMaxTopUps = 4;
// Settling: the unbalanced force is checked every kSettleCheck [s] of simulated time, and not
// before kSettleMin [s] of a phase, so that a phase starting close to balance (the layer just
// cut) runs long enough for the change to travel through the layer (a wave crosses a few metres
// in ~0.01 s).
constexpr double kSettleCheck = 0.01;
constexpr double kSettleMin = 0.05;
// The cut level is found by bisection within H +- kCutRange r_max, in kCutIterations halvings
// (4 r_max / 2^30: below a nanometre).
constexpr double kCutRange = 2;
constexpr int kCutIterations = 30;

// Grains needed for a layer of height h (the estimate scenes are checked with).
std::size_t grains_for(const Medium& m, double h) {
  return std::size_t(common::estimated_grains(m.dimension, m.length, m.width, h, m.mean_radius,
                                              m.radius_spread)) + 1;
}

// A loose cloud above height z0: one grain per node of a lattice of spacing kCloudSpacing r_max,
// jittered; `radius` continues the sample's seeded sequence.
void cloud(const Medium& m, std::size_t n, double z0, RadiusLaw& radius, std::vector<Vec3>& x,
           std::vector<double>& r) {
  std::uniform_real_distribution<double> unit(-1, 1);
  const double rmax = m.max_radius(), spacing = kCloudSpacing * rmax;
  const int nx = std::max(1, int(m.length / spacing));
  const int ny = m.dimension == 2 ? 1 : std::max(1, int(m.width / spacing));
  const double sx = m.length / nx, sy = m.dimension == 2 ? 0 : m.width / ny;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t layer = k / (std::size_t(nx) * ny), cell = k % (std::size_t(nx) * ny);
    const int ix = int(cell % nx), iy = int(cell / nx);
    const double ri = radius();
    const double jx = (0.5 * sx - ri) * unit(radius.rng());
    const double jy = m.dimension == 2 ? 0 : (0.5 * sy - ri) * unit(radius.rng());
    const double jz = (0.5 * spacing - ri) * unit(radius.rng());
    x.emplace_back((ix + 0.5) * sx + jx, m.dimension == 2 ? 0 : (iy + 0.5) * sy + jy,
                   z0 + (layer + 0.5) * spacing + jz);
    r.push_back(ri);
  }
}

// Mean out-of-balance force of the grains relative to their mean weight (Yade's
// "unbalanced force" with the weight as the scale): grains merely rolling on the surface
// (no rolling resistance while depositing) have none, unlike kinetic energy.
double unbalanced(const World& w) {
  const Bodies& B = w.bodies();
  const Vec3 g = w.settings().gravity;
  double out = 0, weight = 0;
  for (std::size_t i = 0; i < w.grain_count(); ++i) {
    out += (B.f[i] + B.m[i] * g).norm();
    weight += B.m[i] * g.norm();
  }
  return weight > 0 ? out / weight : 0.0;
}

void settle(World& w, const DepositionOptions& o, const char* phase) {
  const double t0 = w.time();
  const std::uint64_t chunk = std::max<std::uint64_t>(1, std::uint64_t(kSettleCheck / w.time_step()));
  for (;;) {
    w.run(chunk);
    if (o.progress) o.progress(phase, w.time());
    const double u = unbalanced(w);
    if (w.time() - t0 >= kSettleMin && u < o.settle_ratio) break;
    if (w.time() - t0 > o.max_time) {
      std::ostringstream msg;
      msg << "deposition did not settle within " << o.max_time << " s (" << phase
          << "): unbalanced force ratio " << u;
      throw std::runtime_error(msg.str());
    }
  }
  // At rest: what still rolls or jiggles is stopped.
  for (std::size_t i = 0; i < w.grain_count(); ++i) {
    w.bodies().v[i].setZero();
    w.bodies().w[i].setZero();
  }
}

}  // namespace

double surface_height(const Medium& m, const std::vector<Vec3>& x, const std::vector<double>& r) {
  const double col = 2 * m.mean_radius;
  const int nx = std::max(1, int(m.length / col));
  const int ny = m.dimension == 2 ? 1 : std::max(1, int(m.width / col));
  std::vector<double> top(std::size_t(nx) * ny, -1);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int ix = std::clamp(int(x[i].x() / m.length * nx), 0, nx - 1);
    const int iy = m.dimension == 2 ? 0 : std::clamp(int(x[i].y() / m.width * ny), 0, ny - 1);
    double& t = top[std::size_t(iy) * nx + ix];
    t = std::max(t, x[i].z() + r[i]);
  }
  double sum = 0;
  int n = 0;
  for (double t : top)
    if (t >= 0) {
      sum += t;
      ++n;
    }
  return n ? sum / n : 0.0;
}

namespace {
// Interleaves the bits of three 10-bit cell coordinates (a Morton, or Z-order, code).
std::uint32_t morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint32_t v) {
    v &= 0x3ff;
    v = (v | (v << 16)) & 0x030000ff;
    v = (v | (v << 8)) & 0x0300f00f;
    v = (v | (v << 4)) & 0x030c30c3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
  };
  return spread(x) | (spread(y) << 1) | (spread(z) << 2);
}
}  // namespace

void add_sample(World& world, const Sample& s, std::uint16_t material) {
  // Grains enter in Z-order of cells of one grain diameter, so that neighbours in space are
  // neighbours in memory (the step loop then reads its bodies and contacts in cache order).
  // The order is a function of the sample alone: runs stay reproducible.
  const double cell = 2 * s.medium.max_radius();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = [&](double v) { return std::uint32_t(std::clamp(v / cell, 0.0, 1023.0)); };
    order[i] = {morton(c(s.x[i].x()), c(s.x[i].y()), c(s.x[i].z())), std::uint32_t(i)};
  }
  std::sort(order.begin(), order.end());
  for (const auto& [code, i] : order) {
    const std::size_t b = world.add_grain(s.x[i], s.r[i], material);
    if (!s.fixed.empty() && s.fixed[i]) world.bodies().motion[b] = Motion::fixed;
  }
  world.add_box(s.medium.length, s.medium.width, material);
}

namespace {

// The grains `count` deposits: those of a layer of height H at the expected solid fraction.
std::size_t counted_grains(const Medium& m, double h) {
  return std::size_t(std::llround(common::estimated_grains(m.dimension, m.length, m.width, h, m.mean_radius,
                                                           m.radius_spread)));
}

// `cut`: top the settled layer up until it stands above H, cut it at the level that leaves its
// free surface at H, and let the rest settle again.
void cut_to_thickness(World& w, const Medium& m, const DepositionOptions& o, RadiusLaw& radius) {
  std::vector<Vec3> x;
  std::vector<double> r;
  // Top up while the layer is too thin: a further cloud above it, settled in turn. Thin means
  // the surface is not half a grain (R_m) above H: the cut needs grains to take away.
  const double need = o.thickness + m.mean_radius;
  for (int round = 0; surface_height(m, w.bodies().x, w.bodies().r) < need; ++round) {
    if (round == kMaxTopUps) throw std::runtime_error("deposition: could not reach the thickness");
    double top = 0;
    for (std::size_t i = 0; i < w.grain_count(); ++i)
      top = std::max(top, w.bodies().x[i].z() + w.bodies().r[i]);
    const double missing = need - surface_height(m, w.bodies().x, w.bodies().r);
    x.clear();
    r.clear();
    cloud(m, grains_for(m, kTopUpOverfill * missing + kExtraDiameters * 2 * m.mean_radius), top, radius, x, r);
    for (std::size_t i = 0; i < x.size(); ++i) w.add_grain(x[i], r[i]);
    settle(w, o, "top-up");
  }

  // Cut: grains whose top stands above a level c go, c chosen (by bisection) so that the free
  // surface of what remains stands at H; the rest settles again.
  auto keep = [&](double c) {
    const Bodies& B = w.bodies();
    std::vector<char> cut(B.size(), 0);
    for (std::size_t i = 0; i < B.size(); ++i) cut[i] = B.x[i].z() + B.r[i] > c;
    return cut;
  };
  auto surface_after = [&](double c) {
    const std::vector<char> cut = keep(c);
    std::vector<Vec3> kx;
    std::vector<double> kr;
    for (std::size_t i = 0; i < cut.size(); ++i)
      if (!cut[i]) {
        kx.push_back(w.bodies().x[i]);
        kr.push_back(w.bodies().r[i]);
      }
    return surface_height(m, kx, kr);
  };
  double lo = o.thickness - kCutRange * m.max_radius(), hi = o.thickness + kCutRange * m.max_radius();
  for (int k = 0; k < kCutIterations; ++k) {
    const double c = 0.5 * (lo + hi);
    (surface_after(c) < o.thickness ? lo : hi) = c;
  }
  w.remove_grains(keep(0.5 * (lo + hi)));
  settle(w, o, "cut");
}

}  // namespace

const char* method_name(DepositionMethod m) { return m == DepositionMethod::count ? "count" : "cut"; }

Sample deposit(const Medium& m, const DepositionOptions& o) {
  if (o.thickness < 2 * m.max_radius())
    throw std::invalid_argument("thickness: smaller than one grain diameter");
  Sample s;
  s.medium = m;
  s.method = o.method;
  s.target = o.thickness;
  const bool cut = o.method == DepositionMethod::cut;
  // cut: deposit a little more than needed, then cut; count: exactly the grains of H.
  RadiusLaw radius(m);
  std::vector<Vec3> x;
  std::vector<double> r;
  cloud(m, cut ? grains_for(m, kOverfill * o.thickness + kExtraDiameters * 2 * m.mean_radius) : counted_grains(m, o.thickness),
        0.0, radius, x, r);

  Settings settings;
  settings.dimension = m.dimension;
  settings.newton_damping = o.damping;
  settings.time_step_factor = o.time_step_factor;
  settings.threads = o.threads;
  World w(settings);
  Material mat = Material::deposition();
  mat.density = m.density;
  mat.friction_deg = o.friction_deg;
  w.add_material(mat);
  for (std::size_t i = 0; i < x.size(); ++i) w.add_grain(x[i], r[i]);
  w.add_box(m.length, m.width);
  settle(w, o, "settling");
  if (cut) cut_to_thickness(w, m, o, radius);
  s.x = w.bodies().x;
  s.r = w.bodies().r;
  // Rest exactly: the stored sample is at rest at the positions it settled in.
  s.height = surface_height(m, s.x, s.r);
  s.porosity = interior_porosity(m, s.height, s.x, s.r);
  s.bulk_density = m.density * (1 - s.porosity);
  s.coordination = measure_energy(w).coordination;
  s.settle_time = w.time();
  s.steps = w.steps();
  std::ostringstream c;
  c << "unbalanced force < " << o.settle_ratio << " of the mean grain weight, then velocities zeroed";
  s.criterion = c.str();
  s.quality = bed_quality(m, s.height, s.x, s.r);
  return s;
}

}  // namespace talus
