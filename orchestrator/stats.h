// Per-location statistics (MODEL.md 5.4): sample moments, the Shapiro-Wilk normality test
// (Royston 1995, algorithm AS R94, valid for 3 <= n <= 5000) and the confidence intervals of a
// mean and of a difference of means with Student's t quantiles (Boost.Math).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace talus::orch {

struct Summary {
  std::size_t n = 0;
  double mean = 0;
  double sd = 0;        // sample standard deviation (n - 1); 0 when n < 2
  double cv = 0;        // sd / mean; NaN when mean == 0
  double min = 0, max = 0;
};
Summary summarize(const std::vector<double>& x);

struct ShapiroWilk {
  double w = 0;
  double p = 0;
};
// Empty (with the reason in *why) when n < 3, n > 5000 or all values are equal.
std::optional<ShapiroWilk> shapiro_wilk(std::vector<double> x, std::string* why = nullptr);
// The p-value of a W statistic for a sample of n (Royston's normalizing transformation; exact for
// n = 3), 3 <= n <= 5000.
double shapiro_wilk_p(double w, std::size_t n);

// The upper (1 - confidence) / 2 critical value of Student's t with `dof` degrees of freedom.
double t_critical(double confidence, double dof);

// The confidence interval of one mean: mean +- t* s / sqrt(n), t* with n - 1 dof.
struct MeanInterval {
  double half_width = 0;   // t* s / sqrt(n)
  double low = 0, high = 0;
  double dof = 0;          // n - 1
  double t_star = 0;
};
// Needs n >= 2 (throws std::invalid_argument otherwise).
MeanInterval mean_interval(const Summary& s, double confidence);

// How close the mean of n values drawn without replacement from N is to the mean of all N: the
// half-width of its confidence interval, t* s / sqrt(n) x sqrt((N - n) / (N - 1)) (t* with n - 1
// dof; the finite-population factor makes it 0 once every value is drawn), relative to |mean|.
// +inf when n < 2 (short of all N) or the mean is 0; needs n <= N.
double mean_relative_half_width(const Summary& s, std::size_t population, double confidence);

struct MeanDifference {
  double difference = 0;   // mean1 - mean2
  double half_width = 0;   // t* sqrt(s1^2/n1 + s2^2/n2)
  double low = 0, high = 0;
  double dof = 0;          // k = min(n1 - 1, n2 - 1)
  double t_star = 0;
  double percent = 0;      // half_width / mean2 x 100 (NaN when mean2 == 0)
  bool zero_inside = false;
};
// Needs n >= 2 in both samples (throws std::invalid_argument otherwise).
MeanDifference mean_difference(const Summary& a, const Summary& b, double confidence);

}  // namespace talus::orch
