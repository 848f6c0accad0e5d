#include "jamflow/model/nlls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

namespace jamflow::model {
namespace {

struct CallbackData {
  const NllsProblem* problem;
  std::vector<double> p;
  std::vector<double> r;
};

int residual_callback(const gsl_vector* x, void* data, gsl_vector* f) {
  auto* d = static_cast<CallbackData*>(data);
  for (std::size_t i = 0; i < d->p.size(); ++i) d->p[i] = gsl_vector_get(x, i);
  d->problem->residuals(d->p, d->r);
  for (std::size_t i = 0; i < d->r.size(); ++i) {
    // A non-finite residual (parameters outside the model's domain) becomes a large finite
    // one so that the trust-region step is rejected instead of poisoning the solver.
    const double r = std::isfinite(d->r[i]) ? d->r[i] : 1e100;
    gsl_vector_set(f, i, r);
  }
  return GSL_SUCCESS;
}

// RAII holders so every exit path frees the GSL objects.
struct Workspace {
  gsl_multifit_nlinear_workspace* w = nullptr;
  ~Workspace() {
    if (w) gsl_multifit_nlinear_free(w);
  }
};
struct Matrix {
  gsl_matrix* m = nullptr;
  ~Matrix() {
    if (m) gsl_matrix_free(m);
  }
};

}  // namespace

NllsResult solve_nlls(const NllsProblem& problem) {
  const std::size_t n_par = problem.start.size();
  if (problem.n_data <= n_par) {
    throw std::invalid_argument(
        fmt::format("too few points: {} data for {} parameters (need more data than parameters)", problem.n_data,
                    n_par));
  }
  CallbackData data{&problem, std::vector<double>(n_par), std::vector<double>(problem.n_data)};

  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residual_callback;
  fdf.df = nullptr;  // finite-difference Jacobian
  fdf.fvv = nullptr;
  fdf.n = problem.n_data;
  fdf.p = n_par;
  fdf.params = &data;

  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  params.scale = gsl_multifit_nlinear_scale_more;
  Workspace ws;
  ws.w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, problem.n_data, n_par);
  if (!ws.w) throw std::runtime_error("gsl_multifit_nlinear_alloc failed");

  gsl_vector_const_view x0 = gsl_vector_const_view_array(problem.start.data(), n_par);
  gsl_error_handler_t* previous = gsl_set_error_handler_off();
  gsl_multifit_nlinear_init(&x0.vector, &fdf, ws.w);
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(problem.max_iterations, 1e-10, 1e-10, 1e-12, nullptr, nullptr, &info,
                                                 ws.w);

  NllsResult result;
  result.iterations = gsl_multifit_nlinear_niter(ws.w);
  result.converged = (status == GSL_SUCCESS);
  if (!result.converged) result.message = gsl_strerror(status);

  const gsl_vector* residual = gsl_multifit_nlinear_residual(ws.w);
  gsl_blas_ddot(residual, residual, &result.chi2);
  result.dof = problem.n_data - n_par;

  Matrix covar;
  covar.m = gsl_matrix_alloc(n_par, n_par);
  gsl_matrix* jac = gsl_multifit_nlinear_jac(ws.w);
  gsl_multifit_nlinear_covar(jac, 0.0, covar.m);
  gsl_set_error_handler(previous);

  // Covariance (J^T J)^-1 of the weighted problem; scaled by chi2/dof when the scatter exceeds
  // the error bars (or always, for unit weights), as in GSL's documented nlinear example.
  const double reduced_chi2 = result.chi2 / static_cast<double>(result.dof);
  const double scale = problem.weighted_by_errors ? std::max(1.0, reduced_chi2) : reduced_chi2;
  const gsl_vector* x = gsl_multifit_nlinear_position(ws.w);
  result.params.resize(n_par);
  for (std::size_t i = 0; i < n_par; ++i) {
    result.params[i].value = gsl_vector_get(x, i);
    result.params[i].stderr_ = std::sqrt(scale * gsl_matrix_get(covar.m, i, i));
  }
  return result;
}

}  // namespace jamflow::model
