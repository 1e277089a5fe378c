// Sample moments, Shapiro-Wilk (AS R94) and the CIs of a mean and of a difference of means
// (stats.h).
#include "stats.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace talus::orch {

Summary summarize(const std::vector<double>& x) {
  Summary s;
  s.n = x.size();
  if (x.empty()) {
    s.mean = s.sd = s.cv = s.min = s.max = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  // Two passes (the mean first) for accuracy.
  s.mean = std::accumulate(x.begin(), x.end(), 0.0) / double(s.n);
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / double(s.n - 1)) : 0.0;
  s.cv = s.mean != 0 ? s.sd / s.mean : std::numeric_limits<double>::quiet_NaN();
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

namespace {

// c[0] + c[1] x + ... + c[k-1] x^(k-1)
double polynomial(const double* c, int k, double x) {
  double r = 0;
  for (int i = k - 1; i >= 0; --i) r = r * x + c[i];
  return r;
}

// The p-value from 1 - W (Royston 1995: exact for n = 3; a log-normal approximation of
// gamma - log(1 - W) for 4 <= n <= 11; a normal approximation of log(1 - W) for n >= 12).
double p_from_w1(double w1, std::size_t n) {
  static const double c3[] = {0.544, -0.39978, 0.025054, -6.714e-4};
  static const double c4[] = {1.3822, -0.77857, 0.062767, -0.0020322};
  static const double c5[] = {-1.5861, -0.31082, -0.083751, 0.0038915};
  static const double c6[] = {-0.4803, -0.082676, 0.0030302};
  static const double g[] = {-2.273, 0.459};
  const double dn = double(n);
  if (n == 3) {
    // p = 6/pi (asin(sqrt(W)) - asin(sqrt(3/4))).
    const double p = 6 / M_PI * (std::asin(std::sqrt(std::max(0.0, 1 - w1))) - M_PI / 3);
    return std::clamp(p, 0.0, 1.0);
  }
  if (!(w1 > 0)) return 1.0;  // W = 1: a perfect fit
  double y = std::log(w1);
  double mu, sigma;
  if (n <= 11) {
    const double gamma = polynomial(g, 2, dn);
    if (y >= gamma) return 1e-99;  // far in the tail (as AS R94)
    y = -std::log(gamma - y);
    mu = polynomial(c3, 4, dn);
    sigma = std::exp(polynomial(c4, 4, dn));
  } else {
    const double ln = std::log(dn);
    mu = polynomial(c5, 4, ln);
    sigma = std::exp(polynomial(c6, 3, ln));
  }
  return boost::math::cdf(boost::math::complement(boost::math::normal(mu, sigma), y));
}

}  // namespace

// Royston, P. (1995) "Remark AS R94: a remark on algorithm AS 181: the W-test for normality",
// Applied Statistics 44(4), 547-551: coefficients from the approximations of the expected normal
// order statistics, W as the squared correlation of the ordered sample with them, and the
// p-value from the normalizing transformations (exact for n = 3).
std::optional<ShapiroWilk> shapiro_wilk(std::vector<double> x, std::string* why) {
  auto refuse = [&](const char* reason) -> std::optional<ShapiroWilk> {
    if (why) *why = reason;
    return std::nullopt;
  };
  const std::size_t n = x.size();
  if (n < 3) return refuse("Shapiro-Wilk needs at least 3 values");
  if (n > 5000) return refuse("Shapiro-Wilk (Royston) is valid for at most 5000 values");
  for (double v : x)
    if (!std::isfinite(v)) return refuse("the sample holds non-finite values");
  std::sort(x.begin(), x.end());
  const double range = x.back() - x.front();
  if (!(range > 1e-19 * std::max(1.0, std::fabs(x.back()))))
    return refuse("all values are equal: W is undefined");

  static const double c1[] = {0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056};
  static const double c2[] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
  const boost::math::normal standard;
  const std::size_t half = n / 2;
  const double dn = double(n);
  // Antisymmetric coefficients: a[i] for the i-th smallest (negative) and, with the sign
  // flipped, the i-th largest value.
  std::vector<double> a(half, 0.0);
  if (n == 3) {
    a[0] = std::sqrt(0.5);
  } else {
    std::vector<double> m(half);
    double sum_m2 = 0;
    for (std::size_t i = 0; i < half; ++i) {
      // Blom-type approximation of the expected normal order statistics (upper half, positive).
      m[i] = -boost::math::quantile(standard, (double(i + 1) - 0.375) / (dn + 0.25));
      sum_m2 += m[i] * m[i];
    }
    sum_m2 *= 2;
    const double root = std::sqrt(sum_m2);
    const double u = 1 / std::sqrt(dn);
    const double a1 = m[0] / root + polynomial(c1, 6, u);
    double phi;
    std::size_t first;
    if (n > 5) {
      const double a2 = m[1] / root + polynomial(c2, 6, u);
      phi = (sum_m2 - 2 * m[0] * m[0] - 2 * m[1] * m[1]) / (1 - 2 * a1 * a1 - 2 * a2 * a2);
      a[1] = a2;
      first = 2;
    } else {
      phi = (sum_m2 - 2 * m[0] * m[0]) / (1 - 2 * a1 * a1);
      first = 1;
    }
    a[0] = a1;
    const double scale = std::sqrt(phi);
    for (std::size_t i = first; i < half; ++i) a[i] = m[i] / scale;
  }

  // W = (sum c_i x_(i))^2 / sum (x_i - mean)^2 with c antisymmetric (c_(n+1-i) = a_i,
  // c_i = -a_i), computed as 1 - W to keep precision when W is close to 1. Values scaled by the
  // range.
  double mean_x = 0;
  for (double v : x) mean_x += v / range;
  mean_x /= dn;
  double sxx = 0, sax = 0, saa = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = n - 1 - i;
    double c = 0;
    if (i < j) c = -a[i];
    else if (i > j) c = a[j];
    const double d = x[i] / range - mean_x;
    sxx += d * d;
    sax += c * d;
    saa += c * c;  // sum of c is 0: no centring needed
  }
  const double r = std::sqrt(saa * sxx);
  const double w1 = (r - sax) * (r + sax) / (saa * sxx);  // 1 - W
  ShapiroWilk out;
  out.w = 1 - w1;

  out.p = p_from_w1(w1, n);
  return out;
}

double shapiro_wilk_p(double w, std::size_t n) {
  if (n < 3 || n > 5000) throw std::invalid_argument("Shapiro-Wilk p needs 3 <= n <= 5000");
  return p_from_w1(1 - w, n);
}

double t_critical(double confidence, double dof) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  if (!(dof >= 1)) throw std::invalid_argument("Student's t needs at least 1 degree of freedom");
  const boost::math::students_t t(dof);
  return boost::math::quantile(boost::math::complement(t, (1 - confidence) / 2));
}

MeanInterval mean_interval(const Summary& s, double confidence) {
  if (s.n < 2) throw std::invalid_argument("the confidence interval of a mean needs at least 2 values");
  MeanInterval m;
  m.dof = double(s.n - 1);
  m.t_star = t_critical(confidence, m.dof);
  m.half_width = m.t_star * s.sd / std::sqrt(double(s.n));
  m.low = s.mean - m.half_width;
  m.high = s.mean + m.half_width;
  return m;
}

double mean_relative_half_width(const Summary& s, std::size_t population, double confidence) {
  if (s.n > population) throw std::invalid_argument("more values than the population holds");
  if (s.n == population) return 0;
  if (s.n < 2 || s.mean == 0) return std::numeric_limits<double>::infinity();
  const double n = double(s.n), N = double(population);
  return t_critical(confidence, n - 1) * s.sd / std::sqrt(n) * std::sqrt((N - n) / (N - 1)) / std::abs(s.mean);
}

MeanDifference mean_difference(const Summary& a, const Summary& b, double confidence) {
  if (a.n < 2 || b.n < 2)
    throw std::invalid_argument("the difference of means needs at least 2 values in each sample");
  MeanDifference d;
  d.difference = a.mean - b.mean;
  d.dof = double(std::min(a.n - 1, b.n - 1));
  d.t_star = t_critical(confidence, d.dof);
  d.half_width = d.t_star * std::sqrt(a.sd * a.sd / double(a.n) + b.sd * b.sd / double(b.n));
  d.low = d.difference - d.half_width;
  d.high = d.difference + d.half_width;
  d.percent = b.mean != 0 ? d.half_width / b.mean * 100 : std::numeric_limits<double>::quiet_NaN();
  d.zero_inside = d.low <= 0 && 0 <= d.high;
  return d;
}

}  // namespace talus::orch
