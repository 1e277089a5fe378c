// Energy propagation (energy_propagation.h): the crowns and their recorder.
#include "scenes/energy_propagation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "world.h"

namespace talus {

const char* side_name(Side side) { return side == Side::central ? "central" : "lateral"; }

Crowns::Crowns(const Vec3& p, double h, double half_angle_deg, double reach)
    : p_(p), h_(h), cos_a_(std::cos(half_angle_deg * std::numbers::pi / 180)) {
  if (!(h > 0)) throw std::invalid_argument("crown thickness: must be positive");
  crowns_ = std::max<std::size_t>(1, std::size_t(std::ceil(reach / h)));
  for (std::size_t k = 0; k < crowns_; ++k)
    for (Side s : {Side::central, Side::lateral})
      parts_.push_back({.crown = k,
                        .side = s,
                        .r_in = double(k) * h,
                        .r_out = k + 1 == crowns_ ? std::numeric_limits<double>::infinity() : double(k + 1) * h,
                        .too_small = k == 0});
}

std::size_t Crowns::part_of(const Vec3& x) const {
  const Vec3 d = x - p_;
  const double r = d.norm();
  const double q = r / h_;  // crown floor(q); beyond the last (or not a number): the last
  const std::size_t k = q < double(crowns_ - 1) ? std::size_t(q) : crowns_ - 1;
  const bool central = -d.z() >= r * cos_a_;  // the angle from -z at most a
  return 2 * k + (central ? 0 : 1);
}

EnergyPropagationRecorder::EnergyPropagationRecorder(const EnergyPropagationSpec& spec, Crowns crowns, double dt)
    : crowns_(std::move(crowns)), dt_(dt) {
  out_.impact_point = crowns_.impact_point();
  out_.crown_thickness = crowns_.thickness();
  out_.cone_half_angle_deg = spec.cone_half_angle_deg;
  out_.interval = spec.interval;
  out_.parts = crowns_.parts();
  steps_per_frame_ = std::max<std::uint64_t>(1, std::llround(spec.interval / dt));
}

void EnergyPropagationRecorder::record(const World& w, bool last_step) {
  if (++in_frame_ == steps_per_frame_ || last_step) measure(w);
}

void EnergyPropagationRecorder::measure(const World& w) {
  const auto start = std::chrono::steady_clock::now();
  const Crowns& c = crowns_;
  out_.frames.push_back(
      {w.time() - dt_, measure_energy_parts(w, [&](const Vec3& x) { return c.part_of(x); }, c.size())});
  in_frame_ = 0;
  out_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

EnergyPropagation EnergyPropagationRecorder::finish(const World& w) {
  if (in_frame_) measure(w);
  return std::move(out_);
}

}  // namespace talus
