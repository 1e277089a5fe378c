// Deposition and the sample cache (MODEL.md 5.1).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "helpers.h"
#include "scenes/deposition.h"
#include "scenes/sample_io.h"

using namespace talus;
using talus::test::small_medium;

class Deposition : public ::testing::TestWithParam<int> {};

TEST_P(Deposition, LayerOfRequestedThicknessAndPlausiblePorosity) {
  const Medium m = small_medium(GetParam());
  DepositionOptions o;
  o.thickness = 1.6;  // 8 R_m
  o.threads = 2;
  const Sample s = deposit(m, o);
  EXPECT_NEAR(s.height, o.thickness, m.mean_radius) << "free-surface height";
  if (m.dimension == 3) {
    EXPECT_GT(s.porosity, 0.33);
    EXPECT_LT(s.porosity, 0.48);
  } else {
    EXPECT_GT(s.porosity, 0.10);  // in-plane disk area fraction
    EXPECT_LT(s.porosity, 0.25);
  }
  EXPECT_GT(s.coordination, 3.0);
  // A flat free surface: probed on a grid 2 R_m apart away from the walls by a ball of the
  // smallest grain radius lowered until it touches a grain (a bare vertical line may slip down a
  // gap between three grains of a loose packing: seen 0.8 m deep on this box), every probe lies
  // within a grain diameter of the measured height.
  const double step = 2 * m.mean_radius, edge = 2 * m.max_radius();
  for (double px = edge; px <= m.length - edge; px += step)
    for (double py = (m.dimension == 2 ? 0.0 : edge); py <= (m.dimension == 2 ? 0.0 : m.width - edge);
         py += step) {
      const double ball = m.min_radius();
      double h = 0;
      for (std::size_t i = 0; i < s.size(); ++i) {
        const double dx = s.x[i].x() - px, dy = s.x[i].y() - py, reach = s.r[i] + ball;
        const double d2 = reach * reach - dx * dx - dy * dy;
        if (d2 > 0) h = std::max(h, s.x[i].z() + std::sqrt(d2) - ball);  // the ball's lowest point
      }
      EXPECT_NEAR(h, s.height, 2 * m.max_radius()) << "probe at " << px << ", " << py;
      if (m.dimension == 2) break;
    }
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_GE(s.x[i].z(), s.r[i] * 0.9);
    ASSERT_LE(s.x[i].z() + s.r[i], o.thickness + 1e-9 + 2 * m.max_radius());
    if (m.dimension == 2) {
      ASSERT_EQ(s.x[i].y(), 0.0);
    }
  }
  std::printf("%dD: %zu grains, H = %.3f, porosity %.3f, coordination %.2f\n", m.dimension,
              s.size(), s.height, s.porosity, s.coordination);
}

INSTANTIATE_TEST_SUITE_P(Dimensions, Deposition, ::testing::Values(2, 3));

TEST(SampleCache, RoundTripReuseAndCorruptionDetected) {
  const std::string dir = ::testing::TempDir() + "/talus-cache-test";
  std::filesystem::remove_all(dir);
  Medium m = small_medium(2);
  DepositionOptions o;
  o.thickness = 1.0;
  // Each SampleStore is a new process: an empty memory over the same disk cache.
  bool reused = true;
  SampleStore first(dir), second(dir), third(dir);
  const Sample a = first.get(m, o, &reused);
  EXPECT_FALSE(reused);
  const Sample b = second.get(m, o, &reused);
  EXPECT_TRUE(reused);
  EXPECT_EQ(second.loaded(), 1u);
  EXPECT_EQ(second.prepared(), 0u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]);
    ASSERT_EQ(a.r[i], b.r[i]);
  }
  EXPECT_EQ(a.porosity, b.porosity);
  // Another seed is another sample.
  Medium m2 = m;
  m2.seed = 2;
  EXPECT_NE(sample_key(m, o), sample_key(m2, o));
  // A flipped byte is detected and the sample rebuilt.
  const std::string path = dir + "/" + sample_key(m, o) + ".sample";
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  std::string why;
  EXPECT_FALSE(load_sample(path, &why).has_value());
  EXPECT_NE(why.find("checksum"), std::string::npos) << why;
  const Sample c = third.get(m, o, &reused);
  EXPECT_FALSE(reused);
  EXPECT_EQ(third.prepared(), 1u);
  EXPECT_EQ(third.rejected(), 1u);  // said, and counted
  EXPECT_NE(third.last_rejected().find("checksum"), std::string::npos) << third.last_rejected();
  third.get(m, o, &reused);  // from memory now: nothing more refused
  EXPECT_EQ(third.rejected(), 1u);
  EXPECT_EQ(c.size(), a.size());
  // A truncated or foreign file likewise.
  std::filesystem::resize_file(path, 50);
  EXPECT_FALSE(load_sample(path).has_value());
  std::ofstream(path) << "not a sample";
  EXPECT_FALSE(load_sample(path, &why).has_value());
  EXPECT_NE(why.find("not a Talus sample"), std::string::npos) << why;
  why.clear();
  EXPECT_FALSE(load_sample(dir + "/missing.sample", &why).has_value());
  EXPECT_EQ(why, "");  // a missing file is no refusal
}

// A worker serves a campaign location by location across its cases, so it cycles over all the
// diagram's beds (the 3D diagram has 9 thicknesses): each is read from disk once, not once a job.
TEST(SampleCache, AWorkerCyclingOverNineBedsReadsEachFromDiskOnce) {
  const std::string dir = ::testing::TempDir() + "/talus-cache-cycle";
  std::filesystem::remove_all(dir);
  const Medium base = small_medium(2);
  DepositionOptions o;
  o.thickness = 1.0;
  std::vector<Medium> beds;
  for (int seed = 1; seed <= 9; ++seed) {
    Medium m = base;
    m.seed = seed;
    beds.push_back(m);
  }
  {
    SampleStore preparer(dir);
    for (const Medium& m : beds) preparer.get(m, o);
    ASSERT_EQ(preparer.prepared(), beds.size());
  }
  SampleStore worker(dir);
  for (int pass = 0; pass < 3; ++pass)
    for (const Medium& m : beds) {
      bool reused = false;
      const Sample& s = worker.get(m, o, &reused);
      EXPECT_TRUE(reused);
      EXPECT_EQ(s.medium.seed, m.seed);  // the bed asked for, whatever the memory moved
    }
  EXPECT_EQ(worker.prepared(), 0u);
  EXPECT_EQ(worker.loaded(), beds.size());
  EXPECT_EQ(worker.memory_hits(), 2 * beds.size());
}
