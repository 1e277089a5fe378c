// The bed's measures (scenes/bed_quality.h) on hand-built lattices whose porosity, coordination
// and surface are known in closed form, and the two preparation methods (deposition.method):
// `count` reaches H within one mean grain diameter, the method is part of the sample's key, and
// a bed of either method comes back from the cache bit-identical with the same measures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "common/grain_count.h"
#include "helpers.h"
#include "scenes/bed_quality.h"
#include "scenes/deposition.h"
#include "scenes/sample_io.h"

using namespace talus;
using talus::test::small_medium;

namespace {

// A simple cubic lattice of equal spheres (2D: a square lattice of disks in the plane y = 0)
// filling an L x W box to `layers` layers, neighbours overlapping by 2 R eps, the outer ones on
// the walls by R eps.
struct Lattice {
  Medium medium;
  std::vector<Vec3> x;
  std::vector<double> r;
  double top = 0;  // the top of the highest layer
  Lattice(int dimension, int per_side, int layers, double eps = 1e-9) {
    medium.dimension = dimension;
    medium.mean_radius = 0.2;
    medium.radius_spread = 0;
    const double R = medium.mean_radius, a = 2 * R * (1 - eps);
    medium.length = medium.width = 2 * R * (1 - eps) + (per_side - 1) * a;
    for (int k = 0; k < layers; ++k)
      for (int j = 0; j < (dimension == 2 ? 1 : per_side); ++j)
        for (int i = 0; i < per_side; ++i) {
          x.emplace_back(R * (1 - eps) + i * a, dimension == 2 ? 0.0 : R * (1 - eps) + j * a, R * (1 - eps) + k * a);
          r.push_back(R);
        }
    top = x.back().z() + R;
  }
};

}  // namespace

TEST(BedQuality, CubicLatticeHasItsPorosityCoordinationAndFlatSurface) {
  const Lattice l(3, 10, 8);
  const BedQuality q = bed_quality(l.medium, l.top, l.x, l.r);
  const double solid = std::numbers::pi / 6;  // one sphere per cube of its diameter
  // Every slice of thickness R holds half a layer of spheres: the lattice's porosity in each
  // (exact, but for overlaps of 2e-9 R). The interior porosity is sampled (stratified points
  // R/4 apart): within a few standard errors sqrt(p (1 - p) / N) of the exact value.
  ASSERT_EQ(q.profile.size(), 16u);
  for (const BedSlice& s : q.profile) EXPECT_NEAR(s.porosity, 1 - solid, 1e-6) << "slice at " << s.z_lo;
  EXPECT_NEAR(q.top_porosity, 1 - solid, 1e-6);
  EXPECT_NEAR(q.interior_porosity, 1 - solid, 0.01);
  // Six neighbours inside; a wall takes the place of a missing neighbour at the sides and bottom;
  // the top layer lacks its upper one. Contacts: 3 per grain minus the missing ones at the top,
  // plus the wall contacts.
  const int n = 10, layers = 8;
  const std::size_t grain_pairs = std::size_t(3 * n * n * layers - n * n - n * layers * 2);
  const std::size_t wall_contacts = std::size_t(n * n + 4 * n * layers);
  EXPECT_EQ(q.contacts, grain_pairs + wall_contacts);
  EXPECT_EQ(q.floating, 0u);
  std::size_t top_slice = 0;
  for (std::size_t k = 0; k < q.profile.size(); ++k)
    if (q.profile[k].grains > 0) top_slice = k;
  int layers_seen = 0;
  for (std::size_t k = 0; k < q.profile.size(); ++k) {
    const BedSlice& s = q.profile[k];
    if (s.grains == 0) continue;  // a slice between two layers of centres
    ++layers_seen;
    EXPECT_EQ(s.grains, std::size_t(n * n));
    EXPECT_DOUBLE_EQ(s.coordination, k == top_slice ? 5.0 : 6.0) << "slice " << k;
  }
  EXPECT_EQ(layers_seen, layers);
  // A flat top: every column at the lattice's top.
  EXPECT_NEAR(q.surface.mean, l.top, 1e-12);
  EXPECT_NEAR(q.surface.min, l.top, 1e-12);
  EXPECT_NEAR(q.surface.max, l.top, 1e-12);
  EXPECT_NEAR(q.surface.roughness, 0.0, 1e-9);
  EXPECT_GT(q.surface.columns, 0u);
}

TEST(BedQuality, SquareLatticeOfDisksIn2D) {
  const Lattice l(2, 20, 10);
  const BedQuality q = bed_quality(l.medium, l.top, l.x, l.r);
  const double solid = std::numbers::pi / 4;  // one disk per square of its diameter
  for (const BedSlice& s : q.profile) EXPECT_NEAR(s.porosity, 1 - solid, 1e-6) << "slice at " << s.z_lo;
  EXPECT_NEAR(q.interior_porosity, 1 - solid, 0.015);  // sampled (see above)
  // Four neighbours in the plane; the two side walls and the bottom replace the missing ones.
  const int n = 20, layers = 10;
  EXPECT_EQ(q.contacts, std::size_t(2 * n * layers - n - layers) + std::size_t(n + 2 * layers));
}

TEST(BedQuality, FloatingGrainsAndARoughSurfaceAreSeen) {
  Lattice l(3, 10, 4);
  // One grain held above the centre, touching nothing: floating, and the one high column.
  const double R = l.medium.mean_radius;
  l.x.emplace_back(l.medium.length / 2, l.medium.width / 2, l.top + 3 * R);
  l.r.push_back(R);
  const BedQuality q = bed_quality(l.medium, l.top, l.x, l.r);
  EXPECT_EQ(q.floating, 1u);
  EXPECT_DOUBLE_EQ(q.floating_fraction, 1.0 / double(l.x.size()));
  EXPECT_NEAR(q.surface.max, l.top + 4 * R, 1e-12);
  EXPECT_NEAR(q.surface.min, l.top, 1e-12);
  // One column of N at 4 R above the rest: r.m.s. 4 R sqrt((N - 1)) / N.
  const double N = double(q.surface.columns);
  EXPECT_NEAR(q.surface.roughness, 4 * R * std::sqrt(N - 1) / N, 1e-9);
}

class Preparation : public ::testing::TestWithParam<int> {};

TEST_P(Preparation, CountReachesTheThicknessWithinOneGrainDiameter) {
  const Medium m = small_medium(GetParam());
  DepositionOptions o;
  o.thickness = 1.6;  // 8 R_m
  o.method = DepositionMethod::count;
  o.threads = 2;
  const Sample s = deposit(m, o);
  EXPECT_EQ(s.method, DepositionMethod::count);
  EXPECT_NEAR(s.height, o.thickness, 2 * m.mean_radius);
  EXPECT_EQ(s.quality.floating, 0u);
  // No grain was cut away: the count is the estimate's.
  const double expected = double(std::llround(
      common::estimated_grains(m.dimension, m.length, m.width, o.thickness, m.mean_radius, m.radius_spread)));
  EXPECT_EQ(double(s.size()), expected);
  std::printf("%dD count: %zu grains, H = %.3f (target %.3f), interior porosity %.3f, top %.3f\n", m.dimension,
              s.size(), s.height, o.thickness, s.porosity, s.quality.top_porosity);
}

INSTANTIATE_TEST_SUITE_P(Dimensions, Preparation, ::testing::Values(2, 3));

TEST(Preparation, MethodIsPartOfTheKeyAndBedsSurviveTheCache) {
  const std::string dir = ::testing::TempDir() + "/talus-bed-cache-test";
  std::filesystem::remove_all(dir);
  const Medium m = small_medium(2);
  DepositionOptions cut, count;
  cut.thickness = count.thickness = 1.0;
  count.method = DepositionMethod::count;
  EXPECT_NE(sample_key(m, cut), sample_key(m, count));
  // So are the settling's step and friction: a bed prepared otherwise is another bed.
  DepositionOptions faster = cut, compacted = cut;
  faster.time_step_factor = 2 * cut.time_step_factor;
  compacted.friction_deg = 0;
  EXPECT_NE(sample_key(m, cut), sample_key(m, faster));
  EXPECT_NE(sample_key(m, cut), sample_key(m, compacted));
  for (const DepositionOptions& o : {cut, count}) {
    SampleStore first(dir), second(dir);
    bool reused = true;
    const Sample a = first.get(m, o, &reused);
    EXPECT_FALSE(reused);
    const Sample b = second.get(m, o, &reused);
    EXPECT_TRUE(reused);
    EXPECT_EQ(b.method, o.method);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.x[i], b.x[i]);
      ASSERT_EQ(a.r[i], b.r[i]);
    }
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.quality.top_porosity, b.quality.top_porosity);
    EXPECT_EQ(a.quality.contacts, b.quality.contacts);
    ASSERT_EQ(a.quality.profile.size(), b.quality.profile.size());
    for (std::size_t k = 0; k < a.quality.profile.size(); ++k)
      EXPECT_EQ(a.quality.profile[k].porosity, b.quality.profile[k].porosity);
  }
}

// The compaction option: grains that slide more easily while settling find a denser packing
// (frictionless spheres jam near random close packing, porosity about 0.36; friction holds
// looser arches). Measured on 8 m x 8 m x 3 m: porosity 0.365, 0.384, 0.405, 0.424 at phi = 2,
// 5, 10, 20 deg. Here a smaller box, two seeds each: the ordering holds per seed, by more than
// the seed-to-seed spread (about 0.003; measured here: 0.403, 0.406 at 10 deg, 0.388, 0.390 at 5).
TEST(Preparation, LowerSettlingFrictionPacksDenser) {
  for (std::uint64_t seed : {1u, 2u}) {
    Medium m = small_medium(3);
    m.length = m.width = 4;
    m.seed = seed;
    DepositionOptions loose, dense;
    loose.thickness = dense.thickness = 2;
    loose.time_step_factor = dense.time_step_factor = 0.4;
    loose.threads = dense.threads = 2;
    dense.friction_deg = 5;
    const Sample a = deposit(m, loose), b = deposit(m, dense);
    EXPECT_LT(b.porosity, a.porosity - 0.008) << "seed " << seed;
    EXPECT_GT(b.coordination, a.coordination) << "seed " << seed;
    std::printf("seed %llu: porosity %.4f at phi %.0f, %.4f at phi %.0f\n", (unsigned long long)seed, a.porosity,
                loose.friction_deg, b.porosity, dense.friction_deg);
  }
}
