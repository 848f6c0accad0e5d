#include "jamflow/simulation/autocorrelation.hpp"

#include <algorithm>
#include <cmath>

namespace jamflow::simulation {

namespace {
/// C(k) / C(0) with C(k) = sum_i d_i d_{i+k} / (n - k): the autocorrelation at lag k.
double autocorrelation(const std::vector<double>& d, double c0, std::size_t k) {
  double acc = 0.0;
  for (std::size_t i = 0; i + k < d.size(); ++i) acc += d[i] * d[i + k];
  return acc / static_cast<double>(d.size() - k) / c0;
}
}  // namespace

CorrelatedMean correlated_mean(const std::vector<double>& x, double window_factor) {
  CorrelatedMean r;
  const std::size_t n = x.size();
  if (n == 0) return r;
  for (double v : x) r.mean += v;
  r.mean /= static_cast<double>(n);
  std::vector<double> d(n);
  double c0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = x[i] - r.mean;
    c0 += d[i] * d[i];
  }
  c0 /= static_cast<double>(n);
  if (n < 4 || !(c0 > 0.0)) return r;
  // Sokal (1997), section 3: sum rho(k) until the window M reaches window_factor tau_int,
  // which keeps the estimator's bias and its noise both small.
  double tau = 0.5;
  std::size_t m = 1;
  for (; m < n; ++m) {
    tau += autocorrelation(d, c0, m);
    if (static_cast<double>(m) >= window_factor * tau) break;
  }
  r.tau_int = std::max(tau, 0.5);
  r.window = static_cast<int>(std::min(m, n - 1));
  // Subtracting the sample mean biases c0 low by the variance of the mean, 2 tau c0 / n:
  // dividing by n - 2 tau instead of n corrects it (for white noise, tau = 1/2, it is the
  // familiar n - 1).
  const double n_corrected = std::max(1.0, static_cast<double>(n) - 2.0 * r.tau_int);
  r.stderr = std::sqrt(c0 * 2.0 * r.tau_int / n_corrected);
  return r;
}

}  // namespace jamflow::simulation
