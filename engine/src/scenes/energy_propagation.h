// Energy propagation (MODEL.md 5.6), an analysis of an impact run: the medium split into
// crowns, shells of equal thickness h centred on the impact point p, each split into its central
// part (inside the downward cone of half-angle a from p) and its lateral part; per part and per
// interval, the energy terms and contact counts of MODEL.md 4 (energy.h, which says where each
// term is booked: bodies by their centre, contacts by their contact point, a body's cumulative
// plastic work with the body).
//  - p: the boulder's lowest point at release, where it first touches the layer.
//  - Crown k holds the points with k h <= |x - p| < (k + 1) h (2D: the distance in the x-z
//    plane, where every centre lies); there are as many crowns as reach the farthest corner of
//    the box (up to the boulder's top at release); the last one also holds whatever lies
//    beyond (a grain or a boulder thrown higher): its outer radius is open.
//  - Central: the angle between x - p and the downward vertical is at most a (p itself is
//    central); lateral: the rest, every point above p included.
//  - Every body and every contact point lies in exactly one part, so the parts' sums are the
//    whole sample's bookkeeping, boulders included (their kinetic energy apart, E_kb).
//  - Crown 0, directly under the boulder, holds too few grains for its means: it is reported,
//    flagged too_small (MODEL.md 5.6 leaves it out).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "energy.h"
#include "vec.h"

namespace talus {

class World;

// The scene's option analysis.energy_propagation (schemas/scene.schema.json).
struct EnergyPropagationSpec {
  double crown_thickness_rm = 2;     // h / R_m
  double cone_half_angle_deg = 45;   // a: MODEL.md 5.6, a 90 deg apex angle
  double interval = 0.01;            // between frames [s]
};

enum class Side : std::uint8_t { central, lateral };
const char* side_name(Side side);

// One part of the partition.
struct CrownPart {
  std::size_t crown = 0;
  Side side = Side::central;
  double r_in = 0, r_out = 0;  // [m]; r_out infinite for the last crown
  bool too_small = false;      // crown 0
};

// The partition: parts 2k (crown k central) and 2k + 1 (crown k lateral).
class Crowns {
 public:
  // Crowns of thickness h around p, enough to reach `reach` [m] from it; cone half-angle [deg].
  Crowns(const Vec3& p, double h, double half_angle_deg, double reach);
  std::size_t part_of(const Vec3& x) const;
  std::size_t size() const { return parts_.size(); }
  const std::vector<CrownPart>& parts() const { return parts_; }
  const Vec3& impact_point() const { return p_; }
  double thickness() const { return h_; }

 private:
  Vec3 p_;
  double h_, cos_a_;
  std::size_t crowns_;
  std::vector<CrownPart> parts_;
};

// The measurement at one instant: per part, in the order of Crowns::parts().
struct EnergyFrame {
  double t = 0;  // [s], the time of the step's forces (energy.h)
  std::vector<Energy> parts;
};

// What the analysis hands over with the run's result.
struct EnergyPropagation {
  Vec3 impact_point = Vec3::Zero();
  double crown_thickness = 0;  // h [m]
  double cone_half_angle_deg = 0;
  double interval = 0;         // asked for [s]; frames every steps_per_frame steps of dt
  std::vector<CrownPart> parts;
  std::vector<EnergyFrame> frames;
  double seconds = 0;          // wall time spent measuring: the analysis' own cost [s]
};

// Observes an impact run after each step: counts steps, and measures every part at once
// (measure_energy_parts) when an interval is complete or at the last step; a run stopped early
// gets its open interval closed by finish(), as the series' last row.
class EnergyPropagationRecorder {
 public:
  EnergyPropagationRecorder(const EnergyPropagationSpec& spec, Crowns crowns, double dt);
  void record(const World& world, bool last_step);
  std::size_t frames() const { return out_.frames.size(); }  // measured so far
  EnergyPropagation finish(const World& world);

 private:
  void measure(const World& world);

  Crowns crowns_;
  EnergyPropagation out_;
  double dt_;
  std::uint64_t steps_per_frame_ = 1, in_frame_ = 0;
};

}  // namespace talus
