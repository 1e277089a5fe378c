// orchestrator/stats.cpp against reference values computed with SciPy (stats_vectors.json, made
// by make_stats_vectors.py): sample moments, Shapiro-Wilk W and p (Royston's AS R94), Student's
// t quantiles and the CI of a difference of means (MODEL.md 5.4).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stats.h"

using nlohmann::json;
using namespace talus::orch;

namespace {

const json& vectors() {
  static const json v = [] {
    std::ifstream f(TALUS_STATS_VECTORS);
    return json::parse(f);
  }();
  return v;
}

// SciPy's swilk (Fortran) runs in single precision: its W carries errors of a few 1e-7. Since p
// depends on log(1 - W), that moves p noticeably for large n (W near 1). So: W is compared to
// float precision (the float sums over n values carry ~sqrt(n) rounding errors); the
// transformation W -> p is compared at SciPy's own W; and our p must lie within the p-values of
// SciPy's W +- that precision.
double float_w(std::size_t n) { return 1e-6 * std::max(1.0, std::sqrt(double(n) / 400)); }

}  // namespace

TEST(Stats, VectorsAreThere) {
  ASSERT_GE(vectors()["samples"].size(), 20u);
  ASSERT_GE(vectors()["pairs"].size(), 5u);
}

TEST(Stats, MeanAndSampleStandardDeviation) {
  for (const json& s : vectors()["samples"]) {
    const Summary m = summarize(s["x"].get<std::vector<double>>());
    SCOPED_TRACE(s["name"].get<std::string>());
    EXPECT_EQ(m.n, s["n"].get<std::size_t>());
    EXPECT_NEAR(m.mean, s["mean"].get<double>(), 1e-12 * std::max(1.0, std::fabs(s["mean"].get<double>())));
    EXPECT_NEAR(m.sd, s["sd"].get<double>(), 1e-10 * s["sd"].get<double>());
    EXPECT_NEAR(m.cv, m.sd / m.mean, 1e-15 * std::fabs(m.cv));
  }
}

TEST(Stats, ShapiroWilkMatchesScipy) {
  for (const json& s : vectors()["samples"]) {
    const std::string name = s["name"];
    const std::size_t n = s["n"];
    const double w_ref = s["shapiro_w"], p_ref = s["shapiro_p"];
    const auto sw = shapiro_wilk(s["x"].get<std::vector<double>>());
    ASSERT_TRUE(sw.has_value()) << name;
    EXPECT_NEAR(sw->w, w_ref, float_w(n)) << name;
    EXPECT_NEAR(shapiro_wilk_p(w_ref, n), p_ref, std::max(2e-6, 2e-4 * p_ref)) << name << ": p of SciPy's W";
    // p grows with W.
    const double lo = shapiro_wilk_p(std::max(0.0, w_ref - float_w(n)), n);
    const double hi = shapiro_wilk_p(std::min(1.0, w_ref + float_w(n)), n);
    EXPECT_GE(sw->p, lo - 2e-6) << name;
    EXPECT_LE(sw->p, hi + 2e-6) << name;
    EXPECT_NEAR(sw->p, shapiro_wilk_p(sw->w, n), 1e-12) << name;
  }
}

TEST(Stats, ShapiroWilkSeparatesNormalFromSkewed) {
  // A clearly non-normal sample (exponential, n = 40) is rejected at 1 %, normal ones are not.
  for (const json& s : vectors()["samples"]) {
    const std::string name = s["name"];
    const auto sw = shapiro_wilk(s["x"].get<std::vector<double>>());
    ASSERT_TRUE(sw);
    if (name.rfind("exponential-40", 0) == 0 || name.rfind("exponential-5000", 0) == 0) {
      EXPECT_LT(sw->p, 0.01) << name;
    }
    if (name.rfind("normal-400", 0) == 0 || name.rfind("normal-5000", 0) == 0) {
      EXPECT_GT(sw->p, 0.05) << name;
    }
  }
}

TEST(Stats, ShapiroWilkRefusesWhatItCannotTest) {
  std::string why;
  EXPECT_FALSE(shapiro_wilk({1.0, 2.0}, &why));
  EXPECT_NE(why.find("at least 3"), std::string::npos) << why;
  EXPECT_FALSE(shapiro_wilk({2.0, 2.0, 2.0, 2.0}, &why));
  EXPECT_NE(why.find("equal"), std::string::npos) << why;
  EXPECT_FALSE(shapiro_wilk(std::vector<double>(5001, 1.0), &why));
  EXPECT_NE(why.find("5000"), std::string::npos) << why;
  EXPECT_FALSE(shapiro_wilk({1.0, NAN, 3.0}, &why));
  // Order does not matter.
  const auto a = shapiro_wilk({3.0, 1.0, 7.0, 2.0, 9.5});
  const auto b = shapiro_wilk({1.0, 2.0, 3.0, 7.0, 9.5});
  ASSERT_TRUE(a && b);
  EXPECT_DOUBLE_EQ(a->w, b->w);
  EXPECT_DOUBLE_EQ(a->p, b->p);
}

TEST(Stats, StudentQuantilesMatchScipy) {
  for (const json& q : vectors()["t_quantiles"]) {
    const double want = q["t_star"];
    // SciPy's t.ppf (cephes) agrees with Boost.Math to ~5e-9 relative.
    EXPECT_NEAR(t_critical(q["confidence"], q["dof"]), want, 2e-8 * want)
        << "C = " << q["confidence"] << ", k = " << q["dof"];
  }
  EXPECT_NEAR(t_critical(0.95, 3), 3.182446305284263, 1e-12);
  EXPECT_THROW(t_critical(1.0, 3), std::invalid_argument);
  EXPECT_THROW(t_critical(0.95, 0), std::invalid_argument);
}

TEST(Stats, DifferenceOfMeansMatchesScipy) {
  const json& samples = vectors()["samples"];
  for (const json& p : vectors()["pairs"]) {
    const Summary a = summarize(samples[p["a"].get<std::size_t>()]["x"].get<std::vector<double>>());
    const Summary b = summarize(samples[p["b"].get<std::size_t>()]["x"].get<std::vector<double>>());
    const MeanDifference d = mean_difference(a, b, p["confidence"]);
    SCOPED_TRACE("pair " + p.dump().substr(0, 40));
    EXPECT_EQ(d.dof, p["dof"].get<double>());
    EXPECT_NEAR(d.t_star, p["t_star"].get<double>(), 2e-8 * p["t_star"].get<double>());
    const double scale = std::max(std::fabs(p["low"].get<double>()), std::fabs(p["high"].get<double>()));
    EXPECT_NEAR(d.low, p["low"].get<double>(), 2e-8 * scale);
    EXPECT_NEAR(d.high, p["high"].get<double>(), 2e-8 * scale);
    EXPECT_NEAR(d.percent, p["percent"].get<double>(), 2e-8 * std::fabs(p["percent"].get<double>()));
    EXPECT_EQ(d.zero_inside, p["zero_inside"].get<bool>());
  }
}

TEST(Stats, DifferenceOfMeansByHand) {
  // n1 = 4, n2 = 9: k = 3, t* = 3.182446305284263 (C = 0.95).
  const Summary a = summarize({10, 12, 11, 13});
  const Summary b = summarize({10, 10.5, 11, 11.5, 12, 9.5, 10, 11, 12});
  const MeanDifference d = mean_difference(a, b, 0.95);
  const double half = 3.182446305284263 * std::sqrt(a.sd * a.sd / 4 + b.sd * b.sd / 9);
  EXPECT_DOUBLE_EQ(d.dof, 3);
  EXPECT_NEAR(d.half_width, half, 1e-12);
  EXPECT_NEAR(d.difference, 11.5 - b.mean, 1e-12);
  EXPECT_NEAR(d.percent, half / b.mean * 100, 1e-10);
  EXPECT_TRUE(d.zero_inside);
  EXPECT_THROW(mean_difference(summarize({1.0}), b, 0.95), std::invalid_argument);
}
