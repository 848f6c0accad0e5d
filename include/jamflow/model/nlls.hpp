// Weighted non-linear least squares through GSL's gsl_multifit_nlinear (trust region,
// Levenberg-Marquardt), with parameter uncertainties from the covariance matrix.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace jamflow::model {

// A fitted parameter and its standard error.
struct Param {
  double value = 0.0;
  double stderr_ = 0.0;  // "stderr" is a macro in <cstdio>
};

struct NllsProblem {
  std::size_t n_data = 0;
  std::vector<double> start;       // initial parameter values
  std::vector<std::string> names;  // for messages
  // Writes the n_data weighted residuals r_i = (model_i - y_i)/err_i for parameters p.
  std::function<void(const std::vector<double>& p, std::vector<double>& residuals)> residuals;
  // true: residuals are divided by real error bars, so the covariance is (J^T J)^-1 and is
  // scaled by chi2/dof only when chi2/dof > 1; false (unit weights): always scaled by chi2/dof.
  bool weighted_by_errors = true;
  std::size_t max_iterations = 500;
};

struct NllsResult {
  std::vector<Param> params;
  double chi2 = 0.0;
  std::size_t dof = 0;
  std::size_t iterations = 0;
  bool converged = false;
  std::string message;  // GSL's reason when not converged
};

// Throws std::invalid_argument when n_data <= number of parameters, std::runtime_error when
// GSL fails outright. Jacobian by forward finite differences (GSL's default when df is null).
NllsResult solve_nlls(const NllsProblem& problem);

}  // namespace jamflow::model
