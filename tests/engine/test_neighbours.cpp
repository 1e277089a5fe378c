// The Verlet cell-grid search finds exactly the touching pairs of a brute-force check
// (issue test 9), across rebuilds, with a boulder much larger than a cell and walls.
#include <gtest/gtest.h>

#include <set>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

namespace {
using PairSet = std::set<std::pair<int, int>>;

PairSet brute_pairs(const std::vector<Vec3>& x, const std::vector<double>& r) {
  PairSet s;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if ((x[j] - x[i]).squaredNorm() < (r[i] + r[j]) * (r[i] + r[j])) s.insert({int(i), int(j)});
  return s;
}

PairSet brute_walls(const World& w, const std::vector<Vec3>& x) {
  PairSet s;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t k = 0; k < w.walls().size(); ++k)
      if (w.walls()[k].distance(x[i]) < w.bodies().r[i]) s.insert({int(i), int(k)});
  return s;
}

PairSet engine_set(const std::vector<Contact>& contacts) {
  PairSet s;
  for (const Contact& c : contacts)
    if (c.touching()) s.insert({c.a, c.b});
  return s;
}
}  // namespace

class Neighbours : public ::testing::TestWithParam<int> {};

TEST_P(Neighbours, MatchBruteForceOnRandomPackings) {
  const int seed = GetParam();
  Material soft = frictionless();
  soft.normal_modulus = 1e5;  // random packings overlap: keep the forces gentle
  Settings s;
  s.gravity = Vec3::Zero();
  s.max_overlap = 10;
  s.threads = 2;
  World w(s);
  w.add_material(soft);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double L = 4;
  for (int i = 0; i < 400; ++i) {
    const std::size_t k = w.add_grain(Vec3(L * u(rng), L * u(rng), L * u(rng)), 0.1 + 0.2 * u(rng));
    w.bodies().v[k] = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 4.0;
  }
  const std::size_t b = w.add_boulder(Vec3(2, 2, 2), 1.0);
  w.bodies().v[b] = Vec3(3, 0, 0);
  w.add_box(L, L);
  w.set_time_step(2e-3);
  std::size_t checked = 0, touching = 0;
  for (int step = 0; step < 300; ++step) {
    const std::vector<Vec3> x = w.bodies().x;  // contacts are evaluated at these positions
    w.step();
    const PairSet expected = brute_pairs(x, w.bodies().r);
    ASSERT_EQ(engine_set(w.contacts().pairs), expected) << "step " << step;
    ASSERT_EQ(engine_set(w.contacts().walls), brute_walls(w, x)) << "step " << step;
    touching += expected.size();
    ++checked;
  }
  EXPECT_GT(w.rebuilds(), 5u);
  EXPECT_GT(touching, 300u);
  // The boulder, much larger than a cell, found its partners too.
  std::size_t boulder_contacts = 0;
  for (const Contact& c : w.contacts().pairs) boulder_contacts += c.touching() && c.b == int(b);
  EXPECT_GT(boulder_contacts, 0u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Neighbours, ::testing::Values(1, 2, 3));

// A few grains flying fast through a slow packing (what an impact throws up), with the fast
// bodies' wider margins (broad_phase.h) and without: both find exactly the brute-force pairs at
// every step, the runs agree to the bit (the lists differ only by pairs that do not touch), and
// the margins rebuild the lists less often.
TEST(Neighbours, FastGrainsThroughASlowPackingMatchBruteForceAndRebuildLess) {
  Material soft = frictionless();
  soft.normal_modulus = 1e5;
  auto make = [&](double lifetime_steps) {
    Settings s;
    s.gravity = Vec3(0, 0, -9.81);
    s.max_overlap = 10;
    s.threads = 2;
    s.skin_lifetime_steps = lifetime_steps;
    World w(s);
    w.add_material(soft);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    const double L = 4;
    for (int i = 0; i < 1200; ++i) {
      const std::size_t k = w.add_grain(Vec3(L * u(rng), L * u(rng), L * u(rng)), 0.1 + 0.1 * u(rng));
      // Fast ones fly level, so that they stay among the others (the box has no lid).
      const bool fast = i % 20 == 0;
      const Vec3 along(u(rng) - 0.5, u(rng) - 0.5, fast ? 0 : u(rng) - 0.5);
      w.bodies().v[k] = along.normalized() * (fast ? 15 + 15 * u(rng) : 0.05);
    }
    w.add_box(L, L);
    w.set_time_step(5e-4);
    return w;
  };
  World with = make(kSkinLifetimeSteps), without = make(0);
  std::size_t touching = 0;
  for (int step = 0; step < 400; ++step) {
    const std::vector<Vec3> x = with.bodies().x;
    with.step();
    without.step();
    const PairSet expected = brute_pairs(x, with.bodies().r);
    ASSERT_EQ(engine_set(with.contacts().pairs), expected) << "step " << step;
    ASSERT_EQ(engine_set(with.contacts().walls), brute_walls(with, x)) << "step " << step;
    touching += expected.size();
  }
  for (std::size_t i = 0; i < with.bodies().size(); ++i) {
    ASSERT_EQ(with.bodies().x[i], without.bodies().x[i]) << "body " << i;
    ASSERT_EQ(with.bodies().w[i], without.bodies().w[i]) << "body " << i;
  }
  EXPECT_GT(touching, 1000u);
  EXPECT_LT(2 * with.rebuilds(), without.rebuilds()) << with.rebuilds() << " against " << without.rebuilds();
}
