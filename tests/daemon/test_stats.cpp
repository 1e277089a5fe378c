// orchestrator/stats.cpp against reference values computed with SciPy (stats_vectors.json, made
// by make_stats_vectors.py): sample moments, Shapiro-Wilk W and p (Royston's AS R94), Student's
// t quantiles and the CI of a difference of means (MODEL.md 5.4).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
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

// The reference file against facts that do not come from SciPy (nor from stats.cpp), so that the
// tests below compare with sound values and none of them passes vacuously: every sample is what
// its name says (the normality test below picks samples by name), its mean and s are those of
// its raw values (recomputed here in long double, two passes), every pair's interval is
// mean_a - mean_b +- t* sqrt(s_a^2/n_a + s_b^2/n_b) with k = min(n_a - 1, n_b - 1), and the t
// quantiles obey the closed forms of k = 1 (Cauchy: tan(pi C / 2)) and k = 2
// ((2p - 1) / sqrt(2 p (1 - p)), p = (1 + C) / 2), grow with C and fall with k.
TEST(Stats, VectorFileIsConsistent) {
  const json& samples = vectors()["samples"];
  ASSERT_GE(samples.size(), 20u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const json& s = samples[i];
    const std::string name = s["name"];
    SCOPED_TRACE(name);
    const auto x = s["x"].get<std::vector<double>>();
    const std::size_t n = s["n"];
    EXPECT_EQ(x.size(), n);
    EXPECT_GE(n, 3u);
    EXPECT_LE(n, 5000u);
    const std::string suffix = "-" + std::to_string(n) + "-" + std::to_string(i);
    ASSERT_GT(name.size(), suffix.size());
    EXPECT_EQ(name.substr(name.size() - suffix.size()), suffix);
    names.insert(name.substr(0, name.size() - ("-" + std::to_string(i)).size()));
    long double sum = 0;
    for (double v : x) sum += v;
    const long double mean = sum / n;
    long double squares = 0;
    for (double v : x) squares += (v - mean) * (v - mean);
    const double sd = double(std::sqrt(squares / (n - 1)));
    EXPECT_NEAR(s["mean"].get<double>(), double(mean), 1e-13 * std::max(1.0, std::fabs(double(mean))));
    EXPECT_NEAR(s["sd"].get<double>(), sd, 1e-12 * sd);
  }
  for (const char* wanted : {"exponential-40", "exponential-5000", "normal-400", "normal-5000"})
    EXPECT_TRUE(names.count(wanted)) << wanted << " is used by ShapiroWilkSeparatesNormalFromSkewed";

  ASSERT_GE(vectors()["pairs"].size(), 5u);
  for (const json& p : vectors()["pairs"]) {
    SCOPED_TRACE(p.dump().substr(0, 40));
    ASSERT_LT(p["a"].get<std::size_t>(), samples.size());
    ASSERT_LT(p["b"].get<std::size_t>(), samples.size());
    const json& a = samples[p["a"].get<std::size_t>()];
    const json& b = samples[p["b"].get<std::size_t>()];
    const double na = a["n"], nb = b["n"], sa = a["sd"], sb = b["sd"], mb = b["mean"];
    EXPECT_EQ(p["dof"].get<double>(), std::min(na - 1, nb - 1));
    const double low = p["low"], high = p["high"];
    const double half = p["t_star"].get<double>() * std::sqrt(sa * sa / na + sb * sb / nb);
    const double scale = std::max(std::fabs(low), std::fabs(high));
    EXPECT_NEAR((low + high) / 2, a["mean"].get<double>() - mb, 1e-12 * scale);
    EXPECT_NEAR((high - low) / 2, half, 1e-12 * scale);
    EXPECT_NEAR(p["percent"].get<double>(), half / mb * 100, 1e-10 * std::fabs(p["percent"].get<double>()));
    EXPECT_EQ(p["zero_inside"].get<bool>(), low <= 0 && 0 <= high);
  }

  const json& q = vectors()["t_quantiles"];
  ASSERT_GE(q.size(), 8u);
  std::map<std::pair<double, double>, double> t;  // (C, k) -> t*
  for (const json& e : q) t[{e["confidence"].get<double>(), e["dof"].get<double>()}] = e["t_star"].get<double>();
  // SciPy's t.ppf (cephes, an iterative inversion) is off the closed forms by up to ~4e-11
  // relative on these entries.
  const double ppf_precision = 1e-9;
  int closed_forms = 0;
  for (const auto& [ck, t_star] : t) {
    const auto [c, k] = ck;
    const double p = (1 + c) / 2;
    if (k == 1) {
      EXPECT_NEAR(t_star, std::tan(M_PI * c / 2), ppf_precision * t_star) << "C = " << c;
    }
    if (k == 2) {
      EXPECT_NEAR(t_star, (2 * p - 1) / std::sqrt(2 * p * (1 - p)), ppf_precision * t_star) << "C = " << c;
    }
    closed_forms += k == 1 || k == 2;
    for (const auto& [ck2, t2] : t) {
      if (ck2.first == c && ck2.second > k) {
        EXPECT_LT(t2, t_star) << "C = " << c << ", k = " << k << " < " << ck2.second;
      }
      if (ck2.second == k && ck2.first > c) {
        EXPECT_GT(t2, t_star) << "k = " << k << ", C = " << c << " < " << ck2.first;
      }
    }
  }
  EXPECT_GE(closed_forms, 2);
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
