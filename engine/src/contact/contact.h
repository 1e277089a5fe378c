// One contact (or candidate contact) between two bodies, with its history (MODEL.md 2).
#pragma once
#include <cstdint>

#include "contact/stiffness.h"
#include "vec.h"

namespace talus {

// What a contact did in its last step.
enum ContactState : std::uint8_t {
  kTouching = 1,  // u_n > 0
  kSliding = 2,   // shear force at its Coulomb limit
  kBending = 4,   // bending moment at its limit
  kTwisting = 8,  // twisting moment at its limit
  kReleased = 16, // lost this step: its springs' elastic energy is booked as plastic work
};

// Sphere-sphere: body a < body b, normal n from a to b, forces and moments act on b
// (a receives the opposite). Sphere-wall: a is the body, b the wall index; the wall plays
// the role of A, so n is the wall normal (from the wall to the body) and the forces act on a.
struct Contact {
  std::int32_t a = 0, b = 0;
  std::uint8_t state = 0;
  PairConstants k;
  // History, carried while the contact lives and rotated with its frame.
  Vec3 n = Vec3::Zero();   // contact normal of the last step
  Vec3 fs = Vec3::Zero();  // shear force F_s
  Vec3 mb = Vec3::Zero();  // bending moment M_b (tangential)
  double mt = 0;           // twisting moment M_tw = mt n
  double un = 0;           // overlap u_n
  // Plastic work of the last step: sliding, bending, twisting.
  double work_s = 0, work_b = 0, work_t = 0;

  bool touching() const { return state & kTouching; }
  double fn() const { return k.kn * un; }
  Vec3 force() const { return fn() * n + fs; }     // force on the "B" side
  Vec3 moment() const { return mb + mt * n; }      // moment on the "B" side
  // Elastic energy stored in the contact (MODEL.md 4, E_s).
  double strain_energy() const;
  // Contact lost (u_n <= 0): the normal force, hence every limit, is zero, so the shear and
  // moment springs relax to zero; their elastic energy is this step's plastic work
  // (plastic.h), and the history is forgotten.
  void release();
};

}  // namespace talus
