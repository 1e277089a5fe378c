// The DEM world (world.h): building it, and the step loop (contact pass, body pass, guards).
#include "world.h"

#include <omp.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "contact/law.h"

namespace talus {

World::World(Settings settings) : settings_(settings) { set_threads(settings.threads); }

void World::set_threads(int threads) {
  threads_ = threads > 0 ? threads : omp_get_max_threads();
}

std::uint16_t World::add_material(const Material& m) {
  materials_.push_back(m);
  structure_changed();
  return std::uint16_t(materials_.size() - 1);
}

void World::set_material(std::uint16_t id, const Material& m) {
  materials_.at(id) = m;
  const Bodies& B = bodies_;
  for (Contact& c : contacts_.pairs)
    c.k = pair_constants(materials_[B.material[c.a]], B.r[c.a], materials_[B.material[c.b]],
                         B.r[c.b]);
  for (Contact& c : contacts_.walls) {
    const Wall& w = walls_[c.b];
    c.k = pair_constants(materials_[B.material[c.a]], B.r[c.a], materials_[w.material], B.r[c.a],
                         w.moments);
  }
  if (!dt_fixed_) dt_ = 0;
}

std::size_t World::add_grain(const Vec3& x, double r, std::uint16_t material) {
  if (bodies_.size() != n_grains_)
    throw std::logic_error("grains must be added before boulders");
  if (material >= materials_.size()) throw std::out_of_range("unknown material");
  Vec3 p = x;
  if (settings_.dimension == 2) p.y() = 0;
  bodies_.push(p, r, materials_[material].density, material, Kind::grain);
  ++n_grains_;
  structure_changed();
  return bodies_.size() - 1;
}

std::size_t World::add_boulder(const Vec3& x, double r, std::uint16_t material) {
  if (material >= materials_.size()) throw std::out_of_range("unknown material");
  Vec3 p = x;
  if (settings_.dimension == 2) p.y() = 0;
  bodies_.push(p, r, materials_[material].density, material, Kind::boulder);
  structure_changed();
  return bodies_.size() - 1;
}

std::size_t World::add_wall(const Wall& wall) {
  walls_.push_back(wall);
  walls_.back().normal.normalize();
  structure_changed();
  return walls_.size() - 1;
}

void World::add_box(double length, double width, std::uint16_t material, bool moments) {
  auto wall = [&](Vec3 p, Vec3 n, const char* name) {
    add_wall(Wall{p, n, material, moments, name});
  };
  wall(Vec3::Zero(), Vec3::UnitZ(), "bottom");
  wall(Vec3::Zero(), Vec3::UnitX(), "x0");
  wall(Vec3(length, 0, 0), -Vec3::UnitX(), "x1");
  if (settings_.dimension == 3) {
    wall(Vec3::Zero(), Vec3::UnitY(), "y0");
    wall(Vec3(0, width, 0), -Vec3::UnitY(), "y1");
  }
}

void World::remove_grains(const std::vector<char>& remove) {
  std::size_t gone = 0;
  for (std::size_t i = 0; i < n_grains_; ++i) gone += remove[i] != 0;
  std::vector<char> mask(remove);
  mask.resize(bodies_.size(), 0);
  for (std::size_t i = n_grains_; i < mask.size(); ++i) mask[i] = 0;  // boulders stay
  bodies_.erase_if(mask);
  n_grains_ -= gone;
  contacts_.clear();  // indices changed: contact history cannot follow
  structure_changed();
}

void World::scale_grain_radii(double factor) {
  if (!(factor > 0)) throw std::invalid_argument("radius factor must be positive");
  Bodies& B = bodies_;
  const std::vector<Material>& mats = materials_;
  const std::int64_t n = std::int64_t(n_grains_);
  double rmax = 0;
#pragma omp parallel for schedule(static) num_threads(active_threads_) reduction(max : rmax)
  for (std::int64_t i = 0; i < n; ++i) {
    B.set_radius(std::size_t(i), B.r[i] * factor, mats[B.material[i]].density);
    rmax = std::max(rmax, B.r[i]);
  }
  grown_ += std::max(0.0, rmax - rmax / factor);
  std::vector<Contact>& pairs = contacts_.pairs;
  std::vector<Contact>& wc = contacts_.walls;
#pragma omp parallel num_threads(active_threads_)
  {
#pragma omp for schedule(static) nowait
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      Contact& c = pairs[k];
      c.k = pair_constants(mats[B.material[c.a]], B.r[c.a], mats[B.material[c.b]], B.r[c.b]);
    }
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < wc.size(); ++k) {
      Contact& c = wc[k];
      const Wall& w = walls_[c.b];
      c.k = pair_constants(mats[B.material[c.a]], B.r[c.a], mats[w.material], B.r[c.a], w.moments);
    }
  }
  // The critical step scales with the radii (sqrt(m / k_n) with m ~ r^3, k_n ~ r): an automatic
  // step is taken again once they have changed by 1 % since it was, not at every growth.
  scaled_since_step_ *= factor;
  if (!dt_fixed_ && std::abs(scaled_since_step_ - 1) > 0.01) dt_ = 0;
}

void World::set_wall_velocity(std::size_t wall, const Vec3& velocity) {
  walls_.at(wall).velocity = velocity;
  if (settings_.dimension == 2) walls_[wall].velocity.y() = 0;
}

std::vector<World::WallLoad> World::wall_loads() const {
  std::vector<WallLoad> loads(walls_.size());
  const std::vector<Contact>& wc = contacts_.walls;
  for (std::size_t k = 0; k < wc.size() && k < wall_live_.size(); ++k) {
    const Contact& c = wc[k];
    if (!c.touching()) continue;
    WallLoad& l = loads[c.b];
    l.force -= wall_out_[k].f;
    l.stiffness += c.k.kn;
    ++l.contacts;
  }
  return loads;
}

void World::structure_changed() {
  lists_stale_ = true;
  if (!dt_fixed_) dt_ = 0;
}

void World::set_time_step(double dt) {
  dt_ = dt;
  dt_fixed_ = dt > 0;
}

CriticalStep World::critical_step() const { return talus::critical_step(bodies_, walls_, materials_); }

double World::time_step() {
  if (dt_ <= 0) {
    const CriticalStep c = critical_step();
    if (!std::isfinite(c.dt)) throw std::logic_error("no contact is possible: fix the time step");
    dt_ = settings_.time_step_factor * c.dt;
    scaled_since_step_ = 1;
  }
  return dt_;
}

void World::prepare() {
  time_step();
  active_threads_ = bodies_.size() < kParallelFromBodies ? 1 : threads_;
  if (skin_ <= 0 || lists_stale_) {
    double rmax = 0;
    for (std::size_t i = 0; i < n_grains_; ++i) rmax = std::max(rmax, bodies_.r[i]);
    if (rmax == 0)
      for (double r : bodies_.r) rmax = std::max(rmax, r);
    skin_ = settings_.skin > 0 ? settings_.skin : kSkinPerRadius * rmax;
    skin_cap_ = kMaxMarginPerRadius * rmax;
  }
  // A pair was listed within the sum of its bodies' margins, a body and a wall within twice the
  // body's: the lists hold while every body's displacement and radius growth stay within its
  // margin, and those plus the walls' translation within twice it.
  if (lists_stale_ || excess_ + grown_ > 0 || wall_excess_ + grown_ + moved_ > 0) {
    const double lifetime = settings_.skin_lifetime_steps * dt_;
    broad_.rebuild(bodies_, n_grains_, walls_, materials_, {skin_ / 2, lifetime, skin_cap_},
                   active_threads_, contacts_);
    lists_stale_ = false;
    grown_ = moved_ = 0;
    excess_ = wall_excess_ = -std::numeric_limits<double>::infinity();
  }
}

void World::step() {
  prepare();
  compute_contacts();
  integrate();
  move_walls();
  time_ += dt_;
  ++steps_;
  if (bad_bodies_ > 0 || worst_overlap_ > settings_.max_overlap) raise_guard();
}

void World::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step();
}

// What a touching contact hands its two bodies: the force on B (A gets the opposite), each
// body's moment (the shear force's lever arm plus the rolling and twisting moments), and the
// step's plastic work. ra, rb: the branch lengths r - u_n/2.
World::Exchange World::exchange(const Contact& c, double ra, double rb) {
  const Vec3 nxfs = c.n.cross(c.fs);
  const Vec3 moment = c.moment();
  return {c.force(), -ra * nxfs - moment, moment - rb * nxfs, c.work_s, c.work_b, c.work_t};
}

// Contact forces: every contact from its two bodies' state alone, so contacts are independent
// and the result does not depend on the thread count.
void World::compute_contacts() {
  const double dt = dt_;
  const Vec3* x = bodies_.x.data();
  const Vec3* v = bodies_.v.data();
  const Vec3* w = bodies_.w.data();
  const double* r = bodies_.r.data();
  double worst = 0;
  std::vector<Contact>& pairs = contacts_.pairs;
  std::vector<Contact>& wc = contacts_.walls;
  pair_out_.resize(pairs.size());
  wall_out_.resize(wc.size());
  pair_live_.resize(pairs.size());
  wall_live_.resize(wc.size());
#pragma omp parallel num_threads(active_threads_) reduction(max : worst)
  {
#pragma omp for schedule(static) nowait
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      Contact& c = pairs[p];
      const int a = c.a, b = c.b;
      const Vec3 d = x[b] - x[a];
      const double reach = r[a] + r[b];
      const double d2 = d.squaredNorm();
      if (d2 >= reach * reach || d2 == 0) {
        if (c.state) c.release();
        pair_live_[p] = c.state;
        if (c.state) pair_out_[p] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), c.work_s, c.work_b, c.work_t};
        continue;
      }
      const double dist = std::sqrt(d2);
      ContactMotion m;
      m.n = d / dist;
      m.un = reach - dist;
      const double ra = r[a] - 0.5 * m.un, rb = r[b] - 0.5 * m.un;
      m.v_rel = v[b] - v[a] - (rb * w[b] + ra * w[a]).cross(m.n);
      m.dtheta = (w[b] - w[a]) * dt;
      m.spin = 0.5 * dt * (w[a] + w[b]).dot(m.n);
      apply_contact_law(c, m, dt);
      pair_out_[p] = exchange(c, ra, rb);
      pair_live_[p] = c.state;
      worst = std::max(worst, m.un / std::min(r[a], r[b]));
    }
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < wc.size(); ++k) {
      Contact& c = wc[k];
      const Wall& wall = walls_[c.b];
      const int i = c.a;
      const double un = r[i] - wall.distance(x[i]);
      if (un <= 0) {
        if (c.state) c.release();
        wall_live_[k] = c.state;
        if (c.state) wall_out_[k] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), c.work_s, c.work_b, c.work_t};
        continue;
      }
      ContactMotion m;
      m.n = wall.normal;
      m.un = un;
      m.v_rel = v[i] - wall.velocity - (r[i] - 0.5 * un) * w[i].cross(m.n);
      m.dtheta = w[i] * dt;
      m.spin = 0.5 * dt * w[i].dot(m.n);
      apply_contact_law(c, m, dt);
      wall_out_[k] = exchange(c, 0.0, r[i] - 0.5 * un);
      wall_live_[k] = c.state;
      worst = std::max(worst, un / r[i]);
    }
  }
  worst_overlap_ = worst;
}

// Per body, in a fixed order: sum its contacts' forces and moments, then the leapfrog update
// (MODEL.md 3). Each body is written by one thread only.
void World::integrate() {
  Bodies& B = bodies_;
  const ContactSet& cs = contacts_;
  const double dt = dt_;
  const Vec3 g = settings_.gravity;
  const double lambda = settings_.newton_damping;
  const bool planar = settings_.dimension == 2;
  const double vmax2 = settings_.max_speed * settings_.max_speed;
  const std::vector<Vec3>& ref = broad_.reference();
  const std::vector<double>& margin = broad_.margins();
  std::size_t bad = 0;
  double excess = -std::numeric_limits<double>::infinity(), wall_excess = excess;
#pragma omp parallel for schedule(static) num_threads(active_threads_) reduction(+ : bad) \
    reduction(max : excess, wall_excess)
  for (std::size_t i = 0; i < B.size(); ++i) {
    Vec3 F = Vec3::Zero(), T = Vec3::Zero();
    double ws = 0, wb = 0, wt = 0;
    for (std::uint32_t p = cs.first[i]; p < cs.first[i + 1]; ++p) {  // i is A
      if (!pair_live_[p]) continue;
      const Exchange& e = pair_out_[p];
      F -= e.f;
      T += e.ta;
      ws += 0.5 * e.ws; wb += 0.5 * e.wb; wt += 0.5 * e.wt;
    }
    for (std::uint32_t k = cs.rev_first[i]; k < cs.rev_first[i + 1]; ++k) {  // i is B
      const std::uint32_t p = cs.rev[k];
      if (!pair_live_[p]) continue;
      const Exchange& e = pair_out_[p];
      F += e.f;
      T += e.tb;
      ws += 0.5 * e.ws; wb += 0.5 * e.wb; wt += 0.5 * e.wt;
    }
    for (std::uint32_t k = cs.wall_first[i]; k < cs.wall_first[i + 1]; ++k) {  // i is B
      if (!wall_live_[k]) continue;
      const Exchange& e = wall_out_[k];
      F += e.f;
      T += e.tb;
      ws += e.ws; wb += e.wb; wt += e.wt;
    }
    B.f[i] = F;
    B.t[i] = T;
    auto& d = B.dissipated[i];
    d[0] += ws; d[1] += wb; d[2] += wt;

    Vec3& v = B.v[i];
    Vec3& w = B.w[i];
    switch (B.motion[i]) {
      case Motion::fixed:
        continue;
      case Motion::kinematic:
        break;
      case Motion::dynamic: {
        Vec3 Ft = F + B.m[i] * g;
        if (lambda > 0)  // Newton damping: F_k (1 - lambda sign(F_k v_k))
          for (int k = 0; k < 3; ++k) {
            Ft[k] *= 1 - lambda * std::copysign(1.0, Ft[k] * v[k]);
            T[k] *= 1 - lambda * std::copysign(1.0, T[k] * w[k]);
          }
        v += Ft * (B.inv_m[i] * dt);
        w += T * (B.inv_i[i] * dt);
        if (planar) {
          v.y() = 0;
          w.x() = 0;
          w.z() = 0;
        }
        break;
      }
    }
    B.x[i] += v * dt;
    bad += !(v.squaredNorm() <= vmax2) || !(w.allFinite());
    const double disp = (B.x[i] - ref[i]).norm();
    excess = std::max(excess, disp - margin[i]);
    wall_excess = std::max(wall_excess, disp - 2 * margin[i]);
  }
  bad_bodies_ = bad;
  excess_ = excess;
  wall_excess_ = wall_excess;
}

void World::move_walls() {
  double moved = 0;
  for (Wall& w : walls_) {
    if (w.velocity == Vec3::Zero()) continue;
    w.point += w.velocity * dt_;
    moved = std::max(moved, w.velocity.norm() * dt_);
  }
  moved_ += moved;
}

// Which guard fired, with its diagnosis. A runaway body is a blow-up. An overlap beyond the
// limit is one too when the step exceeds the critical step (leapfrog's growth shows first as
// contacts driven through each other); at a step within it, the integration of each contact is
// sound and the overlap is the contact model's limit: outside validity, not instability.
void World::raise_guard() const {
  std::ostringstream when;
  when << "at t = " << time_ << " s (step " << steps_ << ", dt = " << dt_ << " s)";
  if (bad_bodies_ > 0) {
    std::ostringstream msg;
    msg << "unstable " << when.str() << ": ";
    std::size_t i = 0;
    while (i < bodies_.size() && bodies_.v[i].squaredNorm() <= settings_.max_speed * settings_.max_speed &&
           bodies_.w[i].allFinite())
      ++i;
    msg << bad_bodies_ << " bodies with non-finite or runaway velocity (> " << settings_.max_speed
        << " m/s)";
    if (i < bodies_.size())
      msg << ", first body " << i << " |v| = " << bodies_.v[i].norm() << " m/s, |omega| = " << bodies_.w[i].norm()
          << " rad/s";
    msg << "; the time step is probably too large for the stiffnesses";
    throw Unstable(msg.str());
  }
  const double t_crit = critical_step().dt;
  if (dt_ > t_crit) {
    std::ostringstream msg;
    msg << "unstable " << when.str() << ": overlap reached " << worst_overlap_
        << " of the smaller radius (limit " << settings_.max_overlap << ") with a step "
        << dt_ / t_crit << " times the critical step " << t_crit << " s: the step is too large";
    throw Unstable(msg.str());
  }
  std::ostringstream detail;
  detail << when.str() << " an overlap reached " << worst_overlap_ << " of the smaller radius, "
         << (worst_overlap_ / settings_.max_overlap - 1) * 100 << " % beyond the limit "
         << settings_.max_overlap << ", at a step " << dt_ / t_crit
         << " of the critical step: the contacts are too soft for these loads (grains pushed "
            "through each other)";
  throw OutsideValidity(common::kOverlap, detail.str());
}

std::size_t World::bytes() const {
  const Bodies& B = bodies_;
  const std::size_t per_body = 5 * sizeof(Vec3) + 4 * sizeof(double) + sizeof(std::uint16_t) +
                               2 * sizeof(std::uint8_t) + sizeof(B.dissipated[0]);
  return B.size() * per_body + contacts_.bytes() +
         (pair_out_.capacity() + wall_out_.capacity()) * sizeof(Exchange) + pair_live_.capacity() +
         wall_live_.capacity() + broad_.bytes();
}

}  // namespace talus
