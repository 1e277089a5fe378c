// The series recorder of an impact run (series_recorder.h).
#include "scenes/series_recorder.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "energy.h"
#include "world.h"

namespace talus {

namespace {

double bottom_force(const World& w, std::size_t bottom) {
  double f = 0;
  for (const Contact& c : w.contacts().walls)
    if (c.touching() && std::size_t(c.b) == bottom) f += c.force().z();
  return f;
}

bool touching_anything(const World& w, std::size_t b) {
  const ContactSet& cs = w.contacts();
  for (std::uint32_t k = cs.rev_first[b]; k < cs.rev_first[b + 1]; ++k)
    if (cs.pairs[cs.rev[k]].touching()) return true;
  for (std::uint32_t k = cs.wall_first[b]; k < cs.wall_first[b + 1]; ++k)
    if (cs.walls[k].touching()) return true;
  return false;
}

std::string guard_context(double time_step_factor) {
  std::ostringstream s;
  s << "time_step_factor " << time_step_factor;
  return s.str();
}

}  // namespace

SeriesRecorder::SeriesRecorder(const RecorderSetup& setup) : setup_(setup) {
  rec_.dt = setup.dt;
  rec_.steps_per_row =
      std::max<std::uint64_t>(1, std::llround(setup.series_interval / rec_.dt));
  rec_.steps.reserve(setup.max_steps + 1);
}

// x(t), v(t) from x(t + dt) and v(t + dt / 2) as energy.h says; forces are those of t.
BoulderReading SeriesRecorder::read(const World& w) const {
  const Bodies& B = w.bodies();
  const std::size_t b = setup_.boulder;
  const double dt = rec_.dt, M = B.m[b];
  const Vec3 gravity = w.settings().gravity;
  const double g = -gravity.z();
  const Vec3 v = B.v[b] - 0.5 * dt * (B.f[b] / M + gravity);
  const Vec3 spin = B.w[b] - 0.5 * dt * B.t[b] * B.inv_i[b];
  BoulderReading r;
  r.t = w.time() - dt;
  r.f_boul = B.f[b].z();
  r.v_boul = B.v[b].z() - 0.5 * dt * (B.f[b].z() / M - g);
  r.z_boul = setup_.z0 - (B.x[b].z() - B.v[b].z() * dt);
  r.f_bott = bottom_force(w, setup_.bottom);
  r.vx = v.x();
  r.ek = 0.5 * M * v.squaredNorm() + 0.5 * B.inertia(b) * spin.squaredNorm();
  return r;
}

const BoulderReading& SeriesRecorder::record(const World& w, bool last_step) {
  const BoulderReading& s = rec_.steps.emplace_back(read(w));
  if (!guard_) {
    f_bott0_ = s.f_bott;
    guard_.emplace(w, setup_.ekb0, setup_.energy_tolerance, "the boulder's initial kinetic energy",
                   guard_context(setup_.time_step_factor));
  }
  if (rec_.t_first < 0 && touching_anything(w, setup_.boulder)) rec_.t_first = s.t;
  if (rec_.t_first >= 0 && rec_.t_prime < 0 && s.v_boul > 0) rec_.t_prime = s.t;
  sum_f_boul_ += s.f_boul;
  sum_f_bott_ += s.f_bott;
  if (++in_row_ == rec_.steps_per_row || last_step) write_row(w, true);
  return s;
}

// The open interval's row: forces averaged over its steps, the rest read at its last step.
void SeriesRecorder::write_row(const World& w, bool check_energy) {
  const BoulderReading& s = rec_.steps.back();
  const Energy e = measure_energy(w);
  if (check_energy) guard_->check(w, e);
  const double fb = sum_f_boul_ / double(in_row_), fbott = sum_f_bott_ / double(in_row_);
  rec_.rows.push_back({s.t, fb, s.v_boul, s.z_boul, fbott, fbott - f_bott0_, e.ekb, e.ek, e.es,
                       e.emgh, e.eds, e.edb, e.edt, e.coordination});
  sum_f_boul_ = sum_f_bott_ = 0;
  in_row_ = 0;
}

Recording SeriesRecorder::finish(const World& w) {
  if (in_row_) write_row(w, false);  // a run stopped early: no energy check on the last row
  rec_.v_end = w.bodies().v[setup_.boulder].z();
  rec_.energy_drift = guard_ ? guard_->worst() : 0.0;
  return std::move(rec_);
}

}  // namespace talus
