// Neighbour search: a cell grid sized by the largest grain with Verlet lists (MODEL.md 2 needs
// every touching pair; this finds every pair closer than r_A + r_B + skin). The lists stay valid
// until some body has moved more than skin / 2 since the last rebuild. Boulders, much larger
// than a cell, are kept out of the grid and tested against each grain once per rebuild.
#pragma once
#include <cstdint>
#include <vector>

#include "body.h"
#include "contact/contact.h"
#include "material.h"
#include "wall.h"

namespace talus {

// The default Verlet skin, per largest grain radius (Settings::skin = 0). A trade-off: a larger
// skin lists more candidate pairs to test every step, a smaller one rebuilds more often. With
// 0.2 the lists last until a body has moved 0.1 r_max (several steps for a grain at 20 m/s);
// README "Performance" measured on the reference bed: 69 000 candidates for 26 000 touching
// contacts, about 60 rebuilds per 1000 impact steps.
inline constexpr double kSkinPerRadius = 0.2;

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
               const std::vector<Material>& materials, double skin, int threads,
               ContactSet& set);
  // Positions at the last rebuild (the step loop measures displacements against them).
  const std::vector<Vec3>& reference() const { return ref_; }
  std::size_t rebuilds() const { return rebuilds_; }
  // Memory held by the search itself: grid, scratch rows, reference positions, the spare lists.
  std::size_t bytes() const;

 private:
  void bin(const Bodies& bodies, std::size_t n_grid, double cell);
  template <class Visit>
  void for_each_candidate(const Bodies& bodies, std::size_t n_grid, double skin,
                          std::size_t i, Visit&& visit) const;

  std::vector<Vec3> ref_;  // positions at the last rebuild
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
