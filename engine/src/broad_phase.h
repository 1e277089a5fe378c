// Neighbour search: a cell grid sized by the largest grain with Verlet lists (MODEL.md 2 needs
// every touching pair; this finds every pair closer than r_A + r_B + h_A + h_B, h a body's
// margin). The lists stay valid while every body has moved less than its margin since the last
// rebuild (World::prepare). Boulders, much larger than a cell, are kept out of the grid and tested
// against each grain once per rebuild.
//
// A body's margin is half the skin, or more for a fast one: |v| x kSkinLifetimeSteps steps, up to
// kMaxMarginPerRadius largest grain radii. Without it a few grains thrown into the air by an
// impact, flying at 5-7 m/s far from any other, rebuilt every grain's lists every 7 to 16 steps
// at f 0.4 all through a 3D diagram run (R_b = 6 R_m on H = 20 R_m, 25 514 grains: 288 rebuilds
// in 4357 steps). A fast grain searches a wider block of cells, and the slow grains near it take
// the pairs it finds below its index; which pairs are listed changes, never which ones touch, so
// the run is the same to the bit.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "body.h"
#include "contact/contact.h"
#include "material.h"
#include "wall.h"

namespace talus {

// The default Verlet skin, per largest grain radius (Settings::skin = 0). A trade-off: a larger
// skin lists more candidate pairs to test every step, a smaller one rebuilds more often. With
// 0.2 a slow body's margin is 0.1 r_max (several steps for a grain at 20 m/s); README
// "Performance" measured on the reference bed: 69 000 candidates for 26 000 touching contacts,
// and, at f 0.4, 86 rebuilds per 1000 impact steps with every margin half the skin, 39 with the
// fast bodies' margins.
inline constexpr double kSkinPerRadius = 0.2;
// A fast body's margin: the distance it covers in this many steps at its speed of the rebuild
// (Settings::skin_lifetime_steps; 0 keeps every margin at half the skin), at most this many
// largest grain radii.
inline constexpr double kSkinLifetimeSteps = 50;
inline constexpr double kMaxMarginPerRadius = 1.0;

// How margins are given at a rebuild [m, s].
struct SkinRule {
  double half = 0;      // every body's margin at least: half the skin
  double lifetime = 0;  // a body's margin: |v| x lifetime, when larger (0: half for all)
  double cap = 0;       // at most this
  double margin(double speed) const {
    const double h = speed * lifetime;
    return h > half ? (h < cap ? h : cap) : half;
  }
};

struct ContactSet {
  // Sphere-sphere candidates, sorted by (a, b), a < b.
  std::vector<Contact> pairs;
  std::vector<std::uint32_t> first;  // pairs with a == i: [first[i], first[i + 1])
  std::vector<std::uint32_t> rev_first, rev;  // pairs with b == i: rev[rev_first[i] .. rev_first[i + 1])
  // Sphere-wall candidates, sorted by (body, wall).
  std::vector<Contact> walls;
  std::vector<std::uint32_t> wall_first;  // wall contacts of body i: [wall_first[i], wall_first[i + 1])

  void clear() { *this = ContactSet{}; }
  std::size_t bytes() const {
    return (pairs.capacity() + walls.capacity()) * sizeof(Contact) +
           (first.capacity() + rev_first.capacity() + rev.capacity() + wall_first.capacity()) * sizeof(std::uint32_t);
  }
};

class BroadPhase {
 public:
  // Bodies [0, n_grid) are grains binned in the grid; the rest (boulders) are tested directly.
  void rebuild(const Bodies& bodies, std::size_t n_grid, const std::vector<Wall>& walls,
               const std::vector<Material>& materials, const SkinRule& skin, int threads,
               ContactSet& set);
  // Positions at the last rebuild and each body's margin (the step loop measures displacements
  // against them).
  const std::vector<Vec3>& reference() const { return ref_; }
  const std::vector<double>& margins() const { return margin_; }
  std::size_t rebuilds() const { return rebuilds_; }
  // Memory held by the search itself: grid, scratch rows, reference positions, the spare lists.
  std::size_t bytes() const;

 private:
  void bin(const Bodies& bodies, std::size_t n_grid, double cell);
  template <class Visit>
  void for_each_candidate(const Bodies& bodies, std::size_t n_grid, std::size_t i, Visit&& visit) const;
  template <class Visit>
  void for_each_in_block(const Bodies& bodies, std::size_t i, int reach_cells, Visit&& visit) const;
  void list_fast_pairs(const Bodies& bodies, std::size_t n_grid);

  std::vector<Vec3> ref_;        // positions at the last rebuild
  std::vector<double> margin_;   // each body's margin h [m]
  double half_ = 0;              // a slow body's margin
  int fast_cells_ = 1;           // a fast grain's search: the cells within this many of its own
  std::vector<std::uint32_t> fast_;  // grains with a margin above half_, ascending
  // The pairs (slow a < fast b) that fast grains found, by a: [fast_first_[a], fast_first_[a + 1]).
  std::vector<std::uint32_t> fast_first_, fast_pair_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> fast_found_;  // list_fast_pairs' (a, b), unsorted
  ContactSet spare_;       // the lists before the last rebuild: the next one's buffers
  // Grid: cells of size cell_ over the grains' bounding box, bodies sorted by cell.
  Vec3 origin_ = Vec3::Zero();
  double cell_ = 1;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::uint32_t> cell_of_, cell_start_, cell_items_;
  std::vector<std::uint32_t> count_, scratch_;
  std::size_t rebuilds_ = 0;
};

}  // namespace talus
