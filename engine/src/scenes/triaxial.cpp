// The triaxial test (triaxial.h): the cell of walls, compaction by radius growth, shear with the
// lateral servo, and the strength read from the series.
#include "scenes/triaxial.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "broad_phase.h"
#include "common/mohr_coulomb.h"
#include "common/triaxial.h"
#include "scenes/impact.h"
#include "world.h"

namespace talus {

namespace {

namespace tx = common::triaxial;
constexpr double kPi = std::numbers::pi;

constexpr double kPacking3 = 0.62, kPacking2 = 0.82;  // of the drawn radii in the box
constexpr double kLatticeFill = 0.9;     // start radii: at most this part of half the lattice spacing
constexpr double kAffineResponse = 0.6;  // x E_n: d p / d (ln r) of an affine network
constexpr double kLooseGrowth = 0.1;     // x sigma_3 / E_n: the fastest growth per step
constexpr double kControlCrossings = 1;  // the growth rate is set again every this many wave crossings
constexpr double kNetwork = 1;          // coordination from which a network carries stress
constexpr double kLooseSpeedUp = 4;      // growth that much faster until it first does
constexpr double kLooseCycleGrowth = 0.02;  // but at most this much a control cycle: a network that
                                            // forms within one is found before it is crushed
constexpr double kJammedGrowth = 2;      // the most a jammed cycle grows: x sigma_3 on an affine network
constexpr double kLooseGrowthFloor = 2e-5;  // per step, whatever sigma_3 (low pressures end in time)
constexpr double kBalance = 0.02;        // out-of-balance / contact force, compacted
constexpr double kServoGain = 0.25;
constexpr double kServoIntegral = 0.005;  // per step
constexpr double kServoSpeed = 5;        // x strain rate x L_0 [m/s]
constexpr std::uint64_t kMaxCompactionSteps = 4'000'000;
constexpr int kProgressSteps = 500;

using Clock = std::chrono::steady_clock;

// The walls of the cell and what they measure.
class Cell {
 public:
  Cell(World& world, double side, std::uint16_t material, double depth) : world_(world), depth_(depth) {
    planar_ = world.settings().dimension == 2;
    auto wall = [&](Vec3 p, Vec3 n, const char* name) { return world.add_wall(Wall{p, n, material, false, name}); };
    x0_ = wall(Vec3::Zero(), Vec3::UnitX(), "x0");
    x1_ = wall(Vec3(side, 0, 0), -Vec3::UnitX(), "x1");
    if (!planar_) {
      y0_ = wall(Vec3::Zero(), Vec3::UnitY(), "y0");
      y1_ = wall(Vec3(0, side, 0), -Vec3::UnitY(), "y1");
    }
    z0_ = wall(Vec3::Zero(), Vec3::UnitZ(), "z0");
    z1_ = wall(Vec3(0, 0, side), -Vec3::UnitZ(), "z1");
  }

  double lx() const { return gap(x0_, x1_, 0); }
  double ly() const { return planar_ ? depth_ : gap(y0_, y1_, 1); }
  double h() const { return gap(z0_, z1_, 2); }
  double volume() const { return lx() * ly() * h(); }
  // 2D: the area of the cell; 3D: its volume.
  double extent() const { return planar_ ? lx() * h() : volume(); }

  // Compressive stress on each axis from the last step's loads: the mean of its two walls.
  Vec3 stresses(const std::vector<World::WallLoad>& loads) const {
    Vec3 s;
    s.x() = pair_stress(loads, x0_, x1_, ly() * h());
    s.y() = planar_ ? 0.0 : pair_stress(loads, y0_, y1_, lx() * h());
    s.z() = pair_stress(loads, z0_, z1_, lx() * ly());
    return s;
  }
  double mean(const Vec3& s) const { return planar_ ? 0.5 * (s.x() + s.z()) : (s.x() + s.y() + s.z()) / 3; }
  double lateral(const Vec3& s) const { return planar_ ? s.x() : 0.5 * (s.x() + s.y()); }

  // The press: both axial walls close at `speed` each.
  void press(double speed) {
    world_.set_wall_velocity(z0_, speed * Vec3::UnitZ());
    world_.set_wall_velocity(z1_, -speed * Vec3::UnitZ());
  }

  // The servo: each lateral wall (and the axial ones too when asked) moves by kServoGain of the
  // displacement its contacts' stiffness says brings its stress to sigma_3 (outwards when above),
  // plus its integral term, at most max_speed; a wall that touches nothing moves in at max_speed.
  void servo(const std::vector<World::WallLoad>& loads, double sigma_3, double max_speed, double dt,
             bool axial = false) {
    const double ax = ly() * h(), ay = lx() * h(), az = lx() * ly();
    drive(loads, x0_, ax, sigma_3, max_speed, dt);
    drive(loads, x1_, ax, sigma_3, max_speed, dt);
    if (!planar_) {
      drive(loads, y0_, ay, sigma_3, max_speed, dt);
      drive(loads, y1_, ay, sigma_3, max_speed, dt);
    }
    if (axial) {
      drive(loads, z0_, az, sigma_3, max_speed, dt);
      drive(loads, z1_, az, sigma_3, max_speed, dt);
    }
  }
  // Every wall at rest, the servo's memory cleared.
  void halt() {
    for (std::size_t w = 0; w < world_.walls().size(); ++w) world_.set_wall_velocity(w, Vec3::Zero());
    std::fill(std::begin(integral_), std::end(integral_), 0.0);
  }

 private:
  double gap(std::size_t a, std::size_t b, int axis) const {
    return world_.walls()[b].point[axis] - world_.walls()[a].point[axis];
  }
  double wall_stress(const std::vector<World::WallLoad>& loads, std::size_t w, double area) const {
    return -loads[w].force.dot(world_.walls()[w].normal) / area;
  }
  double pair_stress(const std::vector<World::WallLoad>& loads, std::size_t a, std::size_t b, double area) const {
    return 0.5 * (wall_stress(loads, a, area) + wall_stress(loads, b, area));
  }
  // Proportional on this step's error, plus the integral of the past ones: a wall that must keep
  // moving (the sample dilates or contracts) holds sigma_3 without a standing error.
  void drive(const std::vector<World::WallLoad>& loads, std::size_t w, double area, double sigma_3, double max_speed,
             double dt) {
    const Vec3 n = world_.walls()[w].normal;
    double outward = -max_speed;  // [m/s]
    if (loads[w].stiffness > 0) {
      const double gap = (wall_stress(loads, w, area) - sigma_3) * area / loads[w].stiffness / dt;
      integral_[w] = std::clamp(integral_[w] + kServoIntegral * gap, -max_speed, max_speed);
      outward = kServoGain * gap + integral_[w];
    }
    outward = std::clamp(outward, -max_speed, max_speed);
    world_.set_wall_velocity(w, -outward * n);
  }

  World& world_;
  double depth_;
  bool planar_ = false;
  std::size_t x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0, z0_ = 0, z1_ = 0;
  double integral_[6] = {0, 0, 0, 0, 0, 0};  // per wall: the servo's integral term [m/s]
};

// Touching contacts: grain pairs and grain-wall.
struct Touching {
  std::size_t pairs = 0, walls = 0;
  double mean_normal_force = 0;
};
Touching touching(const World& world) {
  Touching t;
  double sum = 0;
  for (const Contact& c : world.contacts().pairs)
    if (c.touching()) {
      ++t.pairs;
      sum += c.fn();
    }
  for (const Contact& c : world.contacts().walls) t.walls += c.touching();
  t.mean_normal_force = t.pairs ? sum / double(t.pairs) : 0;
  return t;
}

double coordination(const Touching& t, std::size_t n) { return double(2 * t.pairs + t.walls) / double(n); }

// Mean |out-of-balance force| of the grains over their mean contact normal force (no gravity here).
double out_of_balance(const World& world, const Touching& t) {
  if (t.mean_normal_force <= 0) return 1;
  double sum = 0;
  const Bodies& B = world.bodies();
  for (std::size_t i = 0; i < world.grain_count(); ++i) sum += B.f[i].norm();
  return sum / double(world.grain_count()) / t.mean_normal_force;
}

double solid(const World& world, bool planar) {
  double s = 0;
  for (std::size_t i = 0; i < world.grain_count(); ++i) {
    const double r = world.bodies().r[i];
    s += planar ? kPi * r * r : 4.0 / 3.0 * kPi * r * r * r;
  }
  return s;
}

// The grains at `scale` of their drawn radii on a jittered lattice of the side x side cell.
void place(World& world, const std::vector<double>& radii, double side, double scale, int dimension,
           std::mt19937_64& rng) {
  const std::size_t n = radii.size();
  const std::size_t per_side = std::size_t(std::ceil(std::pow(double(n), 1.0 / dimension) - 1e-9));
  const double a = side / double(per_side);
  std::vector<std::size_t> cells(dimension == 2 ? per_side * per_side : per_side * per_side * per_side);
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = k;
  std::shuffle(cells.begin(), cells.end(), rng);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = cells[i];
    const double r = radii[i] * scale;
    const double room = std::max(0.0, 0.5 * a - r);
    const std::size_t ix = c % per_side, rest = c / per_side;
    const std::size_t iy = dimension == 2 ? 0 : rest % per_side, iz = dimension == 2 ? rest : rest / per_side;
    const double x = (double(ix) + 0.5) * a + room * unit(rng);
    const double y = dimension == 2 ? 0.0 : (double(iy) + 0.5) * a + room * unit(rng);
    const double z = (double(iz) + 0.5) * a + room * unit(rng);
    world.add_grain(Vec3(x, y, z), r, 0);
  }
}

// Least-squares slope of y against x.
struct Fit {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  void add(double x, double y) {
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  std::optional<double> slope() const {
    const double d = n * sxx - sx * sx;
    if (n < 3 || !(d > 0)) return std::nullopt;
    return (n * sxy - sx * sy) / d;
  }
};

void check_cancel(const std::atomic<bool>* cancel) {
  if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled("cancelled");
}

}  // namespace

TriaxialPeak triaxial_peak(const std::vector<TriaxialRow>& rows) {
  TriaxialPeak p;
  if (rows.empty()) return p;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].q > rows[p.row].q) p.row = i;
  p.friction_deg = common::friction_angle_deg(rows[p.row].sigma_1, rows[p.row].sigma_3).value_or(0);
  const double spacing = rows.size() > 1 ? (rows.back().axial_strain - rows.front().axial_strain) / double(rows.size() - 1) : 0;
  if (!(spacing > 0)) return p;
  const std::size_t half = std::max<std::size_t>(1, std::size_t(std::lround(0.5 * kDilatancyWindow / spacing)));
  for (std::size_t i = half; i + half < rows.size(); ++i) {
    Fit f;
    for (std::size_t k = i - half; k <= i + half; ++k) f.add(rows[k].axial_strain, rows[k].volumetric_strain);
    const std::optional<double> slope = f.slope();
    if (!slope) continue;
    const double psi = common::dilatancy_angle_deg(*slope);
    if (!p.dilatancy_deg || psi > *p.dilatancy_deg) {
      p.dilatancy_deg = psi;
      p.dilatancy_axial_strain = rows[i].axial_strain;
    }
  }
  return p;
}

TriaxialResult run_triaxial(const TriaxialSpec& spec, const std::function<void(const TriaxialProgress&)>& progress,
                            const std::atomic<bool>* cancel) {
  const auto t0 = Clock::now();
  const Medium& m = spec.medium;
  const bool planar = m.dimension == 2;
  const double sigma_3 = spec.confining_pressure;
  const double depth = 2 * m.mean_radius;  // 2D stresses per unit depth of a mean diameter

  Settings settings;
  settings.dimension = m.dimension;
  settings.gravity = Vec3::Zero();
  settings.time_step_factor = spec.time_step_factor;
  settings.newton_damping = spec.damping;
  settings.threads = spec.threads;
  settings.skin = kSkinPerRadius * m.max_radius();
  World world(settings);

  // Compaction set: no friction, no rolling resistance; the walls keep it for the whole test.
  Material loose = spec.contact;
  loose.density = m.density;
  loose.friction_deg = 0;
  loose.rolling_stiffness = 0;
  loose.rolling_limit = 0;
  world.add_material(loose);             // 0: grains
  const std::uint16_t wall_material = world.add_material(loose);

  RadiusLaw law(m);
  std::vector<double> radii(std::size_t(spec.grains));
  double drawn_solid = 0, r_max = 0;
  for (double& r : radii) {
    r = law();
    r_max = std::max(r_max, r);
    drawn_solid += planar ? kPi * r * r : 4.0 / 3.0 * kPi * r * r * r;
  }
  const double side = planar ? std::sqrt(drawn_solid / kPacking2) : std::cbrt(drawn_solid / kPacking3);
  const std::size_t per_side = std::size_t(std::ceil(std::pow(double(spec.grains), 1.0 / m.dimension) - 1e-9));
  const double start_scale = std::min(1.0, kLatticeFill * 0.5 * side / double(per_side) / r_max);
  place(world, radii, side, start_scale, m.dimension, law.rng());
  Cell cell(world, side, wall_material, depth);

  TriaxialResult out;
  const auto report = [&](const char* stage, double t, double fraction) {
    if (!progress) return;
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    progress({stage, t, fraction, wall > 0 ? double(world.steps()) * double(world.grain_count()) / wall : 0});
  };

  // --- Compaction.
  const double wave = 2 * std::sqrt(spec.contact.normal_modulus / (m.density * 4.0 / 3.0 * kPi));
  const std::uint64_t cycle = std::clamp<std::uint64_t>(
      std::uint64_t(std::ceil(kControlCrossings * side / (wave * world.time_step()))), 10, 500);
  const double fastest = std::max(kLooseGrowth * sigma_3 / spec.contact.normal_modulus, kLooseGrowthFloor);
  // Once jammed, the growth of a cycle is half of what the network's measured response (mean
  // stress per relative radius growth, from the last cycle that grew and gained stress) says
  // brings the stress to sigma_3. The response starts at the affine one, dp = Z E_n phi dr/r /
  // (2 pi) with Z phi / (2 pi) about 0.6, and may fall to a hundredth of it (a frictionless packing
  // rearranges as it grows); a cycle never grows more than would give an affine network
  // kJammedGrowth x sigma_3.
  const double affine = kAffineResponse * spec.contact.normal_modulus;
  const double jammed_cycle = kJammedGrowth * sigma_3 / affine;
  double response = affine, last_growth = 0, last_p = 0;
  double scale = start_scale;
  double p = 0, balance = 1;
  bool jammed = false;  // a network has carried stress
  Vec3 s = Vec3::Zero();
  for (;;) {
    const Touching t = touching(world);
    balance = out_of_balance(world, t);
    if (world.steps() > 0 && std::abs(p / sigma_3 - 1) <= spec.compaction_tolerance && balance <= kBalance) break;
    if (world.steps() >= kMaxCompactionSteps) {
      std::ostringstream msg;
      msg << "compaction did not reach sigma_3 = " << sigma_3 << " Pa within " << kMaxCompactionSteps
          << " steps: mean wall stress " << p << " Pa, out-of-balance " << balance << " of the mean contact force";
      throw std::runtime_error(msg.str());
    }
    // Within the tolerance the radii hold still and the sample settles.
    jammed = jammed || coordination(t, world.grain_count()) >= kNetwork;
    const double error = 1 - p / sigma_3;
    if (last_growth > 0 && p > last_p) response = std::clamp((p - last_p) / last_growth, affine / 100, affine);
    const double growth = !jammed ? std::min(fastest * kLooseSpeedUp * double(cycle), kLooseCycleGrowth)
                          : std::abs(error) <= spec.compaction_tolerance
                              ? 0.0
                              : std::clamp(0.5 * (sigma_3 - p) / response, -jammed_cycle, jammed_cycle);
    last_growth = jammed ? growth : 0;
    last_p = p;
    const double rate = growth / double(cycle);
    const double per_step = 1 + rate;
    Vec3 sum = Vec3::Zero();
    for (std::uint64_t k = 0; k < cycle; ++k) {
      if (rate != 0) world.scale_grain_radii(per_step);
      world.step();
      sum += cell.stresses(world.wall_loads());
    }
    // The cycle's mean: the stress of a vibrating packing, not of one instant of it.
    s = sum / double(cycle);
    p = cell.mean(s);
    scale *= std::pow(per_step, double(cycle));
    check_cancel(cancel);
    report("compaction", world.time(), 0);
  }
  // The axes of a small sample can differ by several per cent at the mean: the walls, servo-
  // controlled as the lateral ones of the shear, even them out while the radii hold.
  const double even_speed = kServoSpeed * spec.strain_rate * side;
  const auto uneven = [&](const Vec3& st) {
    double e = std::max(std::abs(st.x() / sigma_3 - 1), std::abs(st.z() / sigma_3 - 1));
    if (!planar) e = std::max(e, std::abs(st.y() / sigma_3 - 1));
    return e;
  };
  while (uneven(s) > spec.compaction_tolerance || balance > kBalance) {
    if (world.steps() >= kMaxCompactionSteps) {
      std::ostringstream msg;
      msg << "compaction did not even out the axes within " << kMaxCompactionSteps << " steps: stresses " << s.x()
          << ", " << s.y() << ", " << s.z() << " Pa against sigma_3 = " << sigma_3 << " Pa";
      throw std::runtime_error(msg.str());
    }
    Vec3 sum = Vec3::Zero();
    for (std::uint64_t k = 0; k < cycle; ++k) {
      const std::vector<World::WallLoad> loads = world.wall_loads();
      cell.servo(loads, sigma_3, even_speed, world.time_step(), true);
      world.step();
      sum += cell.stresses(world.wall_loads());
    }
    s = sum / double(cycle);
    balance = out_of_balance(world, touching(world));
    check_cancel(cancel);
    report("compaction", world.time(), 0);
  }
  cell.halt();
  p = cell.mean(s);
  TriaxialCompaction& c = out.compaction;
  c.mean_stress = p;
  c.stress_error = std::abs(s.x() / sigma_3 - 1);
  if (!planar) c.stress_error = std::max(c.stress_error, std::abs(s.y() / sigma_3 - 1));
  c.stress_error = std::max(c.stress_error, std::abs(s.z() / sigma_3 - 1));
  const double solid_now = solid(world, planar);
  c.porosity = 1 - solid_now / cell.extent();
  c.radius_scale = scale;
  c.time = world.time();
  c.steps = world.steps();

  // --- Shear, with the law under test.
  Material sheared = spec.contact;
  sheared.density = m.density;
  world.set_material(0, sheared);
  const double h0 = cell.h(), v0 = cell.extent();
  const double t_start = world.time();
  const double max_speed = kServoSpeed * spec.strain_rate * std::max(cell.lx(), h0);
  const double diameter = 2 * m.mean_radius * scale;
  cell.press(0.5 * spec.strain_rate * h0);

  Fit young;
  double next_row = 0;
  double strain = 0;
  std::uint64_t since_report = 0;
  for (;;) {
    const std::vector<World::WallLoad> loads = world.wall_loads();
    s = cell.stresses(loads);
    strain = 1 - cell.h() / h0;
    const double s1 = s.z(), s3 = cell.lateral(s);
    const double q = s1 - s3;
    if (world.steps() > c.steps && strain <= tx::kYoungStrain) young.add(strain, q);
    const bool last = strain >= spec.max_axial_strain;
    if (strain >= next_row || last) {
      const Touching t = touching(world);
      const double p_mean = planar ? 0.5 * (s1 + s3) : (s1 + 2 * s3) / 3;
      const double inertial = p_mean > 0 ? spec.strain_rate * diameter * std::sqrt(m.density / p_mean)
                                         : std::numeric_limits<double>::infinity();
      out.rows.push_back({world.time() - t_start, strain, q, 1 - cell.extent() / v0, s1, s3,
                          coordination(t, world.grain_count()), inertial, 1 - solid_now / cell.extent()});
      out.max_inertial_number = std::max(out.max_inertial_number, inertial);
      if (strain >= tx::kConfinementFromStrain)
        out.sigma3_max_deviation = std::max(out.sigma3_max_deviation, std::abs(s3 / sigma_3 - 1));
      while (next_row <= strain) next_row += spec.series_strain;
    }
    if (last) break;
    cell.servo(loads, sigma_3, max_speed, world.time_step());
    world.step();
    if (++since_report >= kProgressSteps) {
      since_report = 0;
      check_cancel(cancel);
      report("shear", world.time(), std::min(1.0, strain / spec.max_axial_strain));
    }
  }
  if (const std::optional<double> e = young.slope(); e && strain > tx::kYoungStrain) {
    out.young_modulus = e;
  } else {
    std::ostringstream why;
    why << "the shear reached eps_1 = " << strain << " with " << young.n
        << " steps below the fit's " << tx::kYoungStrain;
    out.young_modulus_reason = why.str();
  }
  out.dt = world.dt();
  out.steps = world.steps();
  out.time = world.time();
  out.particle_steps = double(world.steps()) * double(world.grain_count());
  out.threads = world.threads();
  out.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace talus
