// The measures of a prepared bed (bed_quality.h).
#include "scenes/bed_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace talus {

namespace {

// The grid of points porosity is sampled on, in mean radii (R_m / 4: four points per slice).
constexpr double kPointsPerRadius = 4;
// The side-wall margin of the porosity boxes, in r_max (the wall's own layering stays out).
constexpr double kWallMargin = 2;
// The top grain layers: this many mean radii (two grain diameters) below the free surface.
constexpr double kTopLayerRadii = 4;
// The central area of the surface map: the middle half of the box on each side.
constexpr double kCentralFraction = 0.5;
// The surface map's columns, in mean radii: two grain diameters, so that nearly every column
// holds a grain centre of the top layer (with columns of one diameter, about half miss it and the
// map's minimum reads the layers below: measured 1.5 m under a 3 m bed's surface).
constexpr double kColumnRadii = 4;

// Grains binned in cubic cells of one largest diameter: a point or a grain meets only grains of
// its own and the neighbouring cells.
class Cells {
 public:
  Cells(const Medium& m, const std::vector<Vec3>& x) : planar_(m.dimension == 2), cell_(2 * m.max_radius()) {
    double top = 0;
    for (const Vec3& p : x) top = std::max(top, p.z());
    nx_ = std::max(1, int(m.length / cell_) + 1);
    ny_ = planar_ ? 1 : std::max(1, int(m.width / cell_) + 1);
    nz_ = std::max(1, int(top / cell_) + 2);
    bins_.resize(std::size_t(nx_) * ny_ * nz_);
    for (std::size_t i = 0; i < x.size(); ++i) bins_[index(x[i])].push_back(std::uint32_t(i));
  }

  // Calls f(j) for every grain of the cells around p.
  template <class F>
  void around(const Vec3& p, F&& f) const {
    const int cx = ix(p.x()), cy = planar_ ? 0 : iy(p.y()), cz = iz(p.z());
    for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, nz_ - 1); ++z)
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny_ - 1); ++y)
        for (int xx = std::max(cx - 1, 0); xx <= std::min(cx + 1, nx_ - 1); ++xx)
          for (std::uint32_t j : bins_[(std::size_t(z) * ny_ + y) * nx_ + xx])
            if (f(j)) return;  // f returns true to stop
  }

 private:
  int ix(double v) const { return std::clamp(int(v / cell_), 0, nx_ - 1); }
  int iy(double v) const { return std::clamp(int(v / cell_), 0, ny_ - 1); }
  int iz(double v) const { return std::clamp(int(v / cell_), 0, nz_ - 1); }
  std::size_t index(const Vec3& p) const {
    return (std::size_t(iz(p.z())) * ny_ + (planar_ ? 0 : iy(p.y()))) * nx_ + ix(p.x());
  }

  bool planar_;
  double cell_;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::vector<std::uint32_t>> bins_;
};

// A number in [-0.5, 0.5) from a point's grid indices (splitmix64): the jitter of stratified
// sampling, the same on every run.
double jitter(std::uint64_t i, std::uint64_t j, std::uint64_t k, std::uint64_t axis) {
  std::uint64_t z = (i * 0x9e3779b97f4a7c15ULL) ^ (j * 0xbf58476d1ce4e5b9ULL) ^ (k * 0x94d049bb133111ebULL) ^ axis;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return double(z >> 11) * 0x1.0p-53 - 0.5;
}

// Stratified sampling: one point per cell of side h, jittered within it, so that a regular
// packing does not alias with the grid.
double void_fraction(const Cells& cells, const std::vector<Vec3>& x, const std::vector<double>& r,
                     const Vec3& lo, const Vec3& hi, double h, bool planar) {
  std::size_t points = 0, solid = 0;
  const auto n = [&](double a, double b) { return std::max<std::uint64_t>(1, std::uint64_t((b - a) / h + 0.5)); };
  const std::uint64_t nx = n(lo.x(), hi.x()), ny = planar ? 1 : n(lo.y(), hi.y()), nz = n(lo.z(), hi.z());
  const double hx = (hi.x() - lo.x()) / double(nx), hy = planar ? 0.0 : (hi.y() - lo.y()) / double(ny),
               hz = (hi.z() - lo.z()) / double(nz);
  for (std::uint64_t k = 0; k < nz; ++k)
    for (std::uint64_t j = 0; j < ny; ++j)
      for (std::uint64_t i = 0; i < nx; ++i) {
        ++points;
        const Vec3 p(lo.x() + (double(i) + 0.5 + jitter(i, j, k, 1)) * hx,
                     planar ? 0.0 : lo.y() + (double(j) + 0.5 + jitter(i, j, k, 2)) * hy,
                     lo.z() + (double(k) + 0.5 + jitter(i, j, k, 3)) * hz);
        bool inside = false;
        cells.around(p, [&](std::uint32_t g) { return inside = (x[g] - p).squaredNorm() < r[g] * r[g]; });
        solid += inside;
      }
  return points ? 1 - double(solid) / double(points) : 0.0;
}

// Contacts of each grain with the others and with the box's walls (bottom, sides; no lid).
std::vector<int> contacts_per_grain(const Medium& m, const Cells& cells, const std::vector<Vec3>& x,
                                    const std::vector<double>& r, std::size_t* total) {
  const bool planar = m.dimension == 2;
  std::vector<int> n(x.size(), 0);
  std::size_t sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    cells.around(x[i], [&](std::uint32_t j) {
      if (j > i && (x[j] - x[i]).squaredNorm() < (r[i] + r[j]) * (r[i] + r[j])) {
        ++n[i];
        ++n[j];
        ++sum;
      }
      return false;
    });
    const int walls = (x[i].z() < r[i]) + (x[i].x() < r[i]) + (x[i].x() > m.length - r[i]) +
                      (!planar && x[i].y() < r[i]) + (!planar && x[i].y() > m.width - r[i]);
    n[i] += walls;
    sum += std::size_t(walls);
  }
  *total = sum;
  return n;
}

// The part of grain i (a sphere; in 2D the disk it cuts from the plane y = 0) below the level t.
double solid_below(bool planar, double zc, double r, double t) {
  const double u = std::clamp(t - (zc - r), 0.0, 2 * r);  // height of the part below t
  if (!planar) return std::numbers::pi * u * u * (3 * r - u) / 3;
  const double d = r - u;  // from the centre to the level, positive below the centre
  return r * r * std::acos(std::clamp(d / r, -1.0, 1.0)) - d * std::sqrt(std::max(0.0, r * r - d * d));
}

// Void fraction of the horizontal slab [a, b] over the whole box: exact (sphere caps; disk
// segments in 2D), the small overlaps of touching grains aside.
double slab_porosity(const Medium& m, const std::vector<Vec3>& x, const std::vector<double>& r, double a, double b) {
  const bool planar = m.dimension == 2;
  double solid = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].z() + r[i] <= a || x[i].z() - r[i] >= b) continue;
    solid += solid_below(planar, x[i].z(), r[i], b) - solid_below(planar, x[i].z(), r[i], a);
  }
  const double volume = m.length * (planar ? 1.0 : m.width) * (b - a);
  return volume > 0 ? 1 - solid / volume : 0.0;
}

BedSurface surface_map(const Medium& m, const std::vector<Vec3>& x, const std::vector<double>& r) {
  const bool planar = m.dimension == 2;
  BedSurface s;
  const double fx = 0.5 * (1 - kCentralFraction) * m.length, fy = 0.5 * (1 - kCentralFraction) * m.width;
  s.x0 = fx;
  s.x1 = m.length - fx;
  s.y0 = planar ? 0 : fy;
  s.y1 = planar ? 0 : m.width - fy;
  const double col = kColumnRadii * m.mean_radius;
  const int nx = std::max(1, int((s.x1 - s.x0) / col)), ny = planar ? 1 : std::max(1, int((s.y1 - s.y0) / col));
  std::vector<double> top(std::size_t(nx) * ny, -1);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].x() < s.x0 || x[i].x() >= s.x1) continue;
    if (!planar && (x[i].y() < s.y0 || x[i].y() >= s.y1)) continue;
    const int cx = std::clamp(int((x[i].x() - s.x0) / col), 0, nx - 1);
    const int cy = planar ? 0 : std::clamp(int((x[i].y() - s.y0) / col), 0, ny - 1);
    double& t = top[std::size_t(cy) * nx + cx];
    t = std::max(t, x[i].z() + r[i]);
  }
  double sum = 0;
  s.min = 0;
  s.max = 0;
  for (double t : top) {
    if (t < 0) continue;
    s.min = s.columns == 0 ? t : std::min(s.min, t);
    s.max = s.columns == 0 ? t : std::max(s.max, t);
    sum += t;
    ++s.columns;
  }
  if (s.columns > 0) {
    s.mean = sum / double(s.columns);
    double dev2 = 0;
    for (double t : top)
      if (t >= 0) dev2 += (t - s.mean) * (t - s.mean);
    s.roughness = std::sqrt(dev2 / double(s.columns));
  }
  return s;
}

}  // namespace

double interior_porosity(const Medium& m, double height, const std::vector<Vec3>& x, const std::vector<double>& r) {
  double margin = kWallMargin * m.max_radius();
  if (height < 3 * margin) margin = height / 3;
  const bool planar = m.dimension == 2;
  const Vec3 lo(margin, planar ? 0.0 : margin, margin);
  const Vec3 hi(m.length - margin, planar ? 0.0 : m.width - margin, height - margin);
  return void_fraction(Cells(m, x), x, r, lo, hi, m.mean_radius / kPointsPerRadius, planar);
}

BedQuality bed_quality(const Medium& m, double height, const std::vector<Vec3>& x, const std::vector<double>& r) {
  const Cells cells(m, x);
  auto porosity = [&](double z_lo, double z_hi) { return slab_porosity(m, x, r, z_lo, z_hi); };
  BedQuality q;
  q.slice = m.mean_radius;
  std::size_t contacts = 0;
  const std::vector<int> n = contacts_per_grain(m, cells, x, r, &contacts);
  q.contacts = contacts;
  q.floating = std::size_t(std::count(n.begin(), n.end(), 0));
  q.floating_fraction = x.empty() ? 0.0 : double(q.floating) / double(x.size());
  const int slices = std::max(1, int(std::ceil(height / q.slice - 1e-9)));
  for (int k = 0; k < slices; ++k) {
    BedSlice s;
    s.z_lo = k * q.slice;
    s.z_hi = std::min(height, (k + 1) * q.slice);
    s.porosity = porosity(s.z_lo, s.z_hi);
    double sum = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (x[i].z() >= s.z_lo && (x[i].z() < s.z_hi || (k == slices - 1 && x[i].z() >= s.z_hi))) {
        sum += n[i];
        ++s.grains;
      }
    s.coordination = s.grains ? sum / double(s.grains) : 0.0;
    q.profile.push_back(s);
  }
  q.top_hi = height;
  q.top_lo = std::max(0.0, height - kTopLayerRadii * m.mean_radius);
  q.top_porosity = porosity(q.top_lo, q.top_hi);
  q.interior_porosity = interior_porosity(m, height, x, r);
  q.surface = surface_map(m, x, r);
  return q;
}

}  // namespace talus
