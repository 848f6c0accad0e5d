#pragma once
// The error of a mean over a correlated time series, from its integrated autocorrelation
// time (docs/flow-states.md, "Correlated errors"). Block averages underestimate the error
// when the blocks are not much longer than the correlation strain; this estimate does not
// depend on a block length, so the steady state reports both and the target-error stop
// uses the larger.
#include <vector>

namespace jamflow::simulation {

struct CorrelatedMean {
  double mean = 0.0;
  double stderr = 0.0;   ///< sqrt(c0 2 tau_int / (n - 2 tau_int)), c0 the variance of x
  double tau_int = 0.5;  ///< integrated autocorrelation time, in samples (1/2 for white noise)
  int window = 0;        ///< lags summed (Sokal's self-consistent window)
};

/// Mean of x with its error from the integrated autocorrelation time
///   tau_int = 1/2 + sum_{k=1}^{M} rho(k),  the smallest M with M >= window_factor tau_int
/// (Sokal's automatic window). Fewer than 4 samples or a constant series: tau_int = 1/2.
CorrelatedMean correlated_mean(const std::vector<double>& x, double window_factor = 5.0);

}  // namespace jamflow::simulation
