// Determinism across thread counts (issue test 8).
#include <gtest/gtest.h>

#include <cstring>

#include "helpers.h"

using namespace talus;
using namespace talus::test;

namespace {
World bed(int threads) {
  Settings s;
  s.threads = threads;
  World w(s);
  w.add_material(Material::impact());
  add_lattice(w, 5000, 9.6, 7, 0.48);
  return w;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST(Determinism, OneAndTwoThreadsGiveIdenticalBits) {
  World one = bed(1), two = bed(2);
  one.run(500);
  two.run(500);
  EXPECT_GT(measure_energy(one).contacts, 500u);
  EXPECT_GT(one.rebuilds(), 1u);
  EXPECT_TRUE(same_bits(one.bodies().x, two.bodies().x));
  EXPECT_TRUE(same_bits(one.bodies().v, two.bodies().v));
  EXPECT_TRUE(same_bits(one.bodies().w, two.bodies().w));
  EXPECT_TRUE(same_bits(one.bodies().f, two.bodies().f));
  EXPECT_EQ(measure_energy(one).total(), measure_energy(two).total());
  // And a rerun reproduces itself.
  World again = bed(2);
  again.run(500);
  EXPECT_TRUE(same_bits(again.bodies().x, two.bodies().x));
}
