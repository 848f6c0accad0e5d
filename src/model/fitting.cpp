#include "jamflow/model/fitting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <gsl/gsl_fit.h>

namespace jamflow::model {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool all_positive(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v) && v > 0.0; });
}

// Ordinary (weighted) straight-line fit y = a + b x; returns {a, b, chi2}.
struct Line {
  double a = 0.0, b = 0.0, chi2 = 0.0;
};
Line fit_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w) {
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sw += w[i];
    sx += w[i] * x[i];
    sy += w[i] * y[i];
    sxx += w[i] * x[i] * x[i];
    sxy += w[i] * x[i] * y[i];
  }
  Line line;
  const double det = sw * sxx - sx * sx;
  if (det == 0.0) return Line{kNaN, kNaN, kNaN};
  line.b = (sw * sxy - sx * sy) / det;
  line.a = (sy - line.b * sx) / sw;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = line.a + line.b * x[i] - y[i];
    line.chi2 += w[i] * r * r;
  }
  return line;
}

std::size_t count_distinct(const std::vector<double>& values) {
  std::set<long long> keys;
  for (double v : values) keys.insert(std::llround(v * 1e9));
  return keys.size();
}

// Stress at which measured f crosses `level` (linear interpolation in log stress); fallback
// to the median stress.
double crossing_stress(std::vector<std::pair<double, double>> sf, double level) {
  std::sort(sf.begin(), sf.end());
  for (std::size_t i = 1; i < sf.size(); ++i) {
    const auto [s0, f0] = sf[i - 1];
    const auto [s1, f1] = sf[i];
    if ((f0 - level) * (f1 - level) <= 0.0 && f0 != f1) {
      const double t = (level - f0) / (f1 - f0);
      return std::exp(std::log(s0) + t * (std::log(s1) - std::log(s0)));
    }
  }
  return sf[sf.size() / 2].first;
}

// The rows every frictional fit uses: flowing F_A = 0 rows with a finite, positive eta_r;
// >= 5 rows at >= 2 volume fractions (docs/model.md, section 2, item 2).
std::vector<FlowPoint> noncohesive_rows(const std::vector<FlowPoint>& points) {
  std::vector<FlowPoint> rows;
  for (const FlowPoint& p : points) {
    if (p.flowing() && p.F_A == 0.0 && std::isfinite(p.eta_r) && p.eta_r > 0.0) rows.push_back(p);
  }
  std::vector<double> phis;
  for (const auto& p : rows) phis.push_back(p.phi);
  if (rows.size() < 5 || count_distinct(phis) < 2) {
    throw std::invalid_argument(
        fmt::format("frictional fit: too few points: {} flowing F_A = 0 rows at {} volume fractions "
                    "(need >= 5 rows at >= 2 phi)",
                    rows.size(), count_distinct(phis)));
  }
  return rows;
}

bool eta_errors_usable(const std::vector<FlowPoint>& rows) {
  return std::all_of(rows.begin(), rows.end(),
                     [](const FlowPoint& p) { return std::isfinite(p.eta_r_err) && p.eta_r_err > 0.0; });
}

// A row below a curve's viscosity minimum is on the repulsive (shear-thinning) branch when its
// eta_r lies more than 3 combined standard errors above the minimum; within them it is plateau
// (docs/model.md, section 2, "Frictional procedures", step 1).
bool on_repulsive_branch(const FlowPoint& row, const FlowPoint& minimum) {
  const double err = std::hypot(row.eta_r_err, minimum.eta_r_err);
  return row.eta_r - minimum.eta_r > 3.0 * (std::isfinite(err) ? err : 0.0);
}

// eta_r^-1/2 and its standard error err(eta)/(2 eta^3/2): the scale in which both limits are
// straight lines and the model stays finite at and beyond phi_m (docs/model.md, section 2).
std::pair<double, double> inverse_sqrt_viscosity(const FlowPoint& p) {
  return {1.0 / std::sqrt(p.eta_r), 0.5 * p.eta_r_err / std::pow(p.eta_r, 1.5)};
}

// Standard error of g(c0, c1) by the delta method, gradient (g0, g1), covariance of (c0, c1).
double delta_stderr(double g0, double g1, double cov00, double cov01, double cov11) {
  return std::sqrt(g0 * g0 * cov00 + 2.0 * g0 * g1 * cov01 + g1 * g1 * cov11);
}

// Start value of sigma* for the singh2018 fit: f inferred from each viscosity by inverting
// eta_r = alpha (phi_m - phi)^-2, phi_m = phi_J^mu f + phi_J^0 (1 - f) (docs/model.md,
// section 1, "Frictional part") with alpha the geometric mean of the two limits, then the
// stress where that f crosses the level the form reaches at sigma = sigma*.
double sigma_star_from_viscosity(const std::vector<FlowPoint>& rows, const JammingLimitFit& frictionless,
                                 const JammingLimitFit& frictional, FrictionForm form) {
  const double alpha = std::sqrt(frictionless.alpha.value * frictional.alpha.value);
  const double span = frictionless.phi_J.value - frictional.phi_J.value;
  std::vector<std::pair<double, double>> sf;
  for (const FlowPoint& p : rows) {
    const double phi_m = p.phi + std::sqrt(alpha / p.eta_r);
    sf.emplace_back(scaled_stress(p.stress, p.F_A), std::clamp((frictionless.phi_J.value - phi_m) / span, 0.0, 1.0));
  }
  return crossing_stress(sf, form == FrictionForm::stretched ? std::exp(-1.0) : 1.0 - std::exp(-1.0));
}

// alpha^0, alpha^mu, ln sigma* (and ln beta) fitted to all flowing F_A = 0 eta_r with phi_J^0,
// phi_J^mu fixed (docs/model.md, section 1, "Frictional part"; section 2, "Frictional procedures").
NllsResult fit_alpha_and_f(const std::vector<FlowPoint>& rows, double phi_J0, double phi_Jmu,
                           const std::vector<double>& start, FrictionForm form) {
  const bool stretched = form == FrictionForm::stretched;
  const bool weighted = eta_errors_usable(rows);
  NllsProblem problem;
  problem.n_data = rows.size();
  problem.weighted_by_errors = weighted;
  problem.start = start;
  problem.names = {"alpha_0", "alpha_mu", "ln_sigma_star", "ln_beta"};
  problem.names.resize(start.size());
  // Residuals of eta_r^-1/2 = (phi_m - phi) / sqrt(alpha_m) (PRL Eq. 3a): smooth through phi = phi_m,
  // where eta_r itself diverges, so a row near jamming cannot stall the fit (docs/model.md, section 2).
  problem.residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    const FrictionFraction f{form, std::exp(p[2]), stretched ? std::exp(p[3]) : 1.0};
    const FrictionalModel model{phi_J0, phi_Jmu, p[0], p[1], f};
    const bool valid = p[0] > 0.0 && p[1] > 0.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double sigma_hat = scaled_stress(rows[i].stress, rows[i].F_A);
      const double model_inv_sqrt = valid ? (model.phi_m(sigma_hat) - rows[i].phi) / std::sqrt(model.alpha_m(sigma_hat))
                                          : 1e100;
      const auto [inv_sqrt, sd] = inverse_sqrt_viscosity(rows[i]);
      r[i] = (model_inv_sqrt - inv_sqrt) / (weighted ? sd : 1.0);
    }
  };
  const NllsResult result = solve_nlls(problem);
  if (!result.converged) {
    throw std::runtime_error(fmt::format("singh2018 frictional fit did not converge: {}", result.message));
  }
  return result;
}

// fit_alpha_and_f holds phi_J^0, phi_J^mu fixed: their errors are carried into alpha, sigma*, beta
// by refitting with each shifted by its stderr, the changes added in quadrature to the fit's own
// stderr (docs/model.md, section 3). A limit without a finite stderr makes every stderr NaN.
std::vector<Param> with_limit_errors(const std::vector<FlowPoint>& rows, const JammingLimitFit& frictionless,
                                     const JammingLimitFit& frictional, const NllsResult& result, FrictionForm form) {
  std::vector<double> variance, solution;
  for (const Param& p : result.params) {
    variance.push_back(p.stderr_ * p.stderr_);
    solution.push_back(p.value);
  }
  const double phi_J0 = frictionless.phi_J.value, phi_Jmu = frictional.phi_J.value;
  for (const auto& [shift0, shift_mu] :
       {std::pair{frictionless.phi_J.stderr_, 0.0}, std::pair{0.0, frictional.phi_J.stderr_}}) {
    if (!std::isfinite(shift0 + shift_mu)) {
      std::fill(variance.begin(), variance.end(), kNaN);
      break;
    }
    if (shift0 + shift_mu == 0.0) continue;
    const NllsResult shifted = fit_alpha_and_f(rows, phi_J0 + shift0, phi_Jmu + shift_mu, solution, form);
    for (std::size_t i = 0; i < variance.size(); ++i) {
      const double change = shifted.params[i].value - solution[i];
      variance[i] += change * change;
    }
  }
  std::vector<Param> params = result.params;
  for (std::size_t i = 0; i < params.size(); ++i) params[i].stderr_ = std::sqrt(variance[i]);
  return params;
}

}  // namespace

std::string to_string(PhiInterpolation form) {
  return form == PhiInterpolation::divergence ? "divergence" : "piecewise_linear";
}

std::string to_string(FrictionalProcedure procedure) {
  return procedure == FrictionalProcedure::jamflow ? "jamflow" : "singh2018";
}

FrictionalProcedure frictional_procedure_from_string(const std::string& name) {
  if (name == "jamflow") return FrictionalProcedure::jamflow;
  if (name == "singh2018") return FrictionalProcedure::singh2018;
  throw std::invalid_argument(fmt::format("frictional procedure '{}' unknown; allowed: jamflow, singh2018", name));
}

PhiInterpolation phi_interpolation_from_string(const std::string& name) {
  if (name == "divergence") return PhiInterpolation::divergence;
  if (name == "piecewise_linear") return PhiInterpolation::piecewise_linear;
  throw std::invalid_argument(
      fmt::format("phi interpolation '{}' unknown; allowed: divergence, piecewise_linear", name));
}

FrictionFraction FrictionFractionFit::model() const {
  FrictionFraction f;
  f.form = form;
  f.sigma_star = sigma_star.value;
  f.beta = form == FrictionForm::stretched ? beta.value : 1.0;
  return f;
}

FrictionalModel FrictionalFit::model() const {
  FrictionalModel m;
  m.phi_J0 = phi_J0.value;
  m.phi_Jmu = phi_Jmu.value;
  m.alpha0 = alpha0.value;
  m.alpha_mu = alpha_mu.value;
  m.f = f.model();
  return m;
}

HerschelBulkley HerschelBulkleyFit::model() const { return HerschelBulkley{sigma_y.value, K.value, n.value}; }

// ---------------------------------------------------------------- f(sigma)

FrictionFractionFit fit_friction_fraction(const std::vector<double>& sigma_hat, const std::vector<double>& f,
                                          const std::vector<double>& f_err, FrictionForm form) {
  const std::size_t n_par = form == FrictionForm::stretched ? 2 : 1;
  if (sigma_hat.size() <= n_par) {
    throw std::invalid_argument(
        fmt::format("f fit: too few points with frictional_fraction ({}, need > {})", sigma_hat.size(), n_par));
  }
  const bool weighted = all_positive(f_err);
  std::vector<std::pair<double, double>> sf;
  for (std::size_t i = 0; i < sigma_hat.size(); ++i) sf.emplace_back(sigma_hat[i], f[i]);
  // Start: sigma* where f = e^-1 (stretched) or 1 - e^-1 (WC), both exact for beta = 1.
  const double start_star = crossing_stress(sf,
                                            form == FrictionForm::stretched ? std::exp(-1.0) : 1.0 - std::exp(-1.0));

  // Fit log(sigma*) and log(beta) so that both stay positive.
  NllsProblem problem;
  problem.n_data = sigma_hat.size();
  problem.weighted_by_errors = weighted;
  problem.start = {std::log(start_star)};
  if (n_par == 2) problem.start.push_back(0.0);
  problem.residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    FrictionFraction model;
    model.form = form;
    model.sigma_star = std::exp(p[0]);
    model.beta = n_par == 2 ? std::exp(p[1]) : 1.0;
    for (std::size_t i = 0; i < sigma_hat.size(); ++i) {
      r[i] = (model.value(sigma_hat[i]) - f[i]) / (weighted ? f_err[i] : 1.0);
    }
  };
  const NllsResult result = solve_nlls(problem);
  FrictionFractionFit fit;
  fit.form = form;
  fit.sigma_star.value = std::exp(result.params[0].value);
  fit.sigma_star.stderr_ = fit.sigma_star.value * result.params[0].stderr_;  // delta method
  if (n_par == 2) {
    fit.beta.value = std::exp(result.params[1].value);
    fit.beta.stderr_ = fit.beta.value * result.params[1].stderr_;
  }
  fit.points = sigma_hat.size();
  fit.chi2 = result.chi2;
  fit.dof = result.dof;
  return fit;
}

// ---------------------------------------------------------------- frictional part

FrictionalFit fit_frictional(const std::vector<FlowPoint>& points, FrictionForm form) {
  const std::vector<FlowPoint> rows = noncohesive_rows(points);
  std::vector<double> phis;
  for (const auto& p : rows) phis.push_back(p.phi);

  // 1. f(sigma_hat) from the measured frictional fractions.
  std::vector<double> s, fr, fr_err;
  for (const auto& p : rows) {
    if (!std::isfinite(p.frictional_fraction)) continue;
    s.push_back(scaled_stress(p.stress, p.F_A));
    fr.push_back(p.frictional_fraction);
    fr_err.push_back(p.frictional_fraction_err);
  }
  FrictionalFit fit;
  fit.f = fit_friction_fraction(s, fr, fr_err, form);
  const FrictionFraction f_model = fit.f.model();

  // 2. Start values: eta^-1/2 = (phi_J - phi)/sqrt(alpha) is linear in phi in the frictionless
  // (f ~ 0) and frictional (f ~ 1) limits of PRL Eq. 3.
  auto limit_line = [&](bool frictional_limit, double& phi_J, double& alpha) {
    std::vector<double> x, y, w;
    for (const auto& p : rows) {
      const double fv = f_model.value(scaled_stress(p.stress, p.F_A));
      if (frictional_limit ? fv > 0.5 : fv < 0.5) {
        x.push_back(p.phi);
        y.push_back(1.0 / std::sqrt(p.eta_r));
        w.push_back(1.0);
      }
    }
    if (count_distinct(x) < 2) return;
    const Line line = fit_line(x, y, w);
    if (std::isfinite(line.b) && line.b < 0.0) {
      phi_J = -line.a / line.b;
      alpha = 1.0 / (line.b * line.b);
    }
  };
  const double phi_max = *std::max_element(phis.begin(), phis.end());
  double phi_J0 = phi_max + 0.05, alpha0 = 1.0, phi_Jmu = phi_max + 0.01, alpha_mu = 1.0;
  limit_line(false, phi_J0, alpha0);
  limit_line(true, phi_Jmu, alpha_mu);

  const bool weighted = eta_errors_usable(rows);
  NllsProblem problem;
  problem.n_data = rows.size();
  problem.weighted_by_errors = weighted;
  problem.start = {phi_J0, phi_Jmu, alpha0, alpha_mu};
  problem.names = {"phi_J_0", "phi_J_mu", "alpha_0", "alpha_mu"};
  problem.residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    FrictionalModel model{p[0], p[1], p[2], p[3], f_model};
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double eta = model.viscosity(rows[i].phi, scaled_stress(rows[i].stress, rows[i].F_A));
      r[i] = (eta - rows[i].eta_r) / (weighted ? rows[i].eta_r_err : 1.0);
    }
  };
  const NllsResult result = solve_nlls(problem);
  if (!result.converged) {
    throw std::runtime_error(fmt::format("frictional fit did not converge: {}", result.message));
  }
  fit.phi_J0 = result.params[0];
  fit.phi_Jmu = result.params[1];
  fit.alpha0 = result.params[2];
  fit.alpha_mu = result.params[3];
  fit.points = rows.size();
  fit.chi2 = result.chi2;
  fit.dof = result.dof;
  return fit;
}

// ---------------------------------------------------------------- singh2018 procedure

JammingLimitRows select_jamming_limit_rows(const std::vector<FlowPoint>& points, double limit_stress_ratio) {
  // docs/model.md, section 2, "Frictional procedures", rule for the limit rows.
  const auto usable = [](const FlowPoint& p) { return p.flowing() && std::isfinite(p.eta_r) && p.eta_r > 0.0; };
  double top_stress = 0.0;
  for (const FlowPoint& p : points) {
    if (p.F_A == 0.0 && usable(p)) top_stress = std::max(top_stress, p.stress);
  }
  JammingLimitRows limits;
  for (const FlowCurve& curve : group_flow_curves(points)) {
    if (curve.F_A != 0.0) continue;
    std::vector<FlowPoint> flowing;
    for (const FlowPoint& p : curve.points) {
      if (usable(p)) flowing.push_back(p);
    }
    if (flowing.size() < 2) continue;  // one row cannot tell which limit or branch it is on
    // The low-stress plateau is the viscosity minimum: below it the repulsion thins the suspension
    // (docs/model.md: "the repulsive branch"), above it friction thickens it.
    const auto plateau = std::min_element(flowing.begin(), flowing.end(),
                                          [](const FlowPoint& a, const FlowPoint& b) { return a.eta_r < b.eta_r; });
    limits.frictionless.push_back(*plateau);
    for (auto p = flowing.begin(); p != flowing.end(); ++p) {
      if (p >= plateau || !on_repulsive_branch(*p, *plateau)) limits.branch.push_back(*p);
    }
    const FlowPoint& top = flowing.back();
    if (&top == &*plateau) continue;  // the curve never leaves the plateau
    const bool jams_above = std::any_of(curve.points.begin(), curve.points.end(), [&](const FlowPoint& p) {
      return p.state == kStateShearJammed && p.stress > top.stress;
    });
    if (!jams_above && top.stress >= limit_stress_ratio * top_stress) limits.frictional.push_back(top);
  }
  return limits;
}

JammingLimitFit fit_jamming_limit(const std::vector<FlowPoint>& rows, const std::string& name) {
  // eta_r^-1/2 = (phi_J - phi)/sqrt(alpha) = c0 + c1 phi: phi_J = -c0/c1, alpha = 1/c1^2
  // (docs/model.md, section 2, "Frictional procedures"); err(eta^-1/2) = err(eta)/(2 eta^3/2).
  std::vector<double> x, y, w;
  for (const FlowPoint& p : rows) {
    const auto [inv_sqrt, sd] = inverse_sqrt_viscosity(p);
    x.push_back(p.phi);
    y.push_back(inv_sqrt);
    w.push_back(1.0 / (sd * sd));
  }
  if (count_distinct(x) < 2) {
    throw std::invalid_argument(
        fmt::format("{} limit: rows at {} volume fraction(s), need >= 2 (docs/model.md: which rows are limits)", name,
                    count_distinct(x)));
  }
  const bool weighted = all_positive(w) && eta_errors_usable(rows);
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, chi2 = 0;
  if (weighted) {
    gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &chi2);
  } else {  // covariance from the scatter (GSL), undefined for two points
    gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &chi2);
  }
  if (!(c1 < 0.0)) {
    throw std::invalid_argument(
        fmt::format("{} limit: eta_r^-1/2 does not fall with phi (slope {:.3g}), so it shows no jamming point", name,
                    c1));
  }
  JammingLimitFit fit;
  fit.dof = x.size() - 2;
  fit.chi2 = chi2;
  // Weighted: scaled up by chi2/dof when the scatter exceeds the error bars (docs/model.md, section 3).
  const double scale = weighted && fit.dof > 0 ? std::max(1.0, chi2 / static_cast<double>(fit.dof)) : 1.0;
  cov00 *= scale;
  cov01 *= scale;
  cov11 *= scale;
  fit.phi_J = {-c0 / c1, delta_stderr(-1.0 / c1, c0 / (c1 * c1), cov00, cov01, cov11)};
  fit.alpha = {1.0 / (c1 * c1), delta_stderr(0.0, -2.0 / (c1 * c1 * c1), cov00, cov01, cov11)};
  fit.phi = x;
  for (const FlowPoint& p : rows) fit.sigma_hat.push_back(scaled_stress(p.stress, p.F_A));
  return fit;
}

FrictionalFit fit_frictional_singh2018(const std::vector<FlowPoint>& points, FrictionForm form,
                                       double limit_stress_ratio) {
  if (!(limit_stress_ratio > 0.0 && limit_stress_ratio <= 1.0)) {
    throw std::invalid_argument(fmt::format("limit_stress_ratio = {} must be in (0, 1]", limit_stress_ratio));
  }
  noncohesive_rows(points);  // for its check only: throws unless >= 5 flowing F_A = 0 rows at >= 2 phi, as jamflow
  const JammingLimitRows limits = select_jamming_limit_rows(points, limit_stress_ratio);
  const std::vector<FlowPoint>& rows = limits.branch;
  const JammingLimitFit frictionless = fit_jamming_limit(limits.frictionless, "frictionless");
  const JammingLimitFit frictional = fit_jamming_limit(limits.frictional, "frictional");
  if (!(frictional.phi_J.value < frictionless.phi_J.value)) {
    throw std::invalid_argument(
        fmt::format("singh2018: the frictional limit phi_J^mu = {:.4g} is not below the frictionless phi_J^0 = {:.4g}",
                    frictional.phi_J.value, frictionless.phi_J.value));
  }

  const std::size_t n_f = form == FrictionForm::stretched ? 2 : 1;
  if (rows.size() <= 2 + n_f) {
    throw std::invalid_argument(
        fmt::format("singh2018: {} flowing F_A = 0 rows on the frictional branch, need > {}", rows.size(), 2 + n_f));
  }
  std::vector<double> start = {frictionless.alpha.value, frictional.alpha.value,
                               std::log(sigma_star_from_viscosity(rows, frictionless, frictional, form))};
  if (n_f == 2) start.push_back(0.0);
  const NllsResult result = fit_alpha_and_f(rows, frictionless.phi_J.value, frictional.phi_J.value, start, form);
  const std::vector<Param> params = with_limit_errors(rows, frictionless, frictional, result, form);

  FrictionalFit fit;
  fit.procedure = FrictionalProcedure::singh2018;
  fit.frictionless_limit = frictionless;
  fit.frictional_limit = frictional;
  fit.phi_J0 = frictionless.phi_J;
  fit.phi_Jmu = frictional.phi_J;
  fit.alpha0 = params[0];
  fit.alpha_mu = params[1];
  fit.f.form = form;
  fit.f.sigma_star.value = std::exp(params[2].value);
  fit.f.sigma_star.stderr_ = fit.f.sigma_star.value * params[2].stderr_;  // delta method
  if (n_f == 2) {
    fit.f.beta.value = std::exp(params[3].value);
    fit.f.beta.stderr_ = fit.f.beta.value * params[3].stderr_;
  }
  fit.points = fit.f.points = rows.size();
  fit.chi2 = fit.f.chi2 = result.chi2;
  fit.dof = fit.f.dof = result.dof;
  return fit;
}

// ---------------------------------------------------------------- Herschel-Bulkley

std::vector<std::size_t> select_herschel_bulkley_points(const FlowCurve& curve) {
  std::vector<std::size_t> flowing;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    const FlowPoint& p = curve.points[i];
    if (p.flowing() && std::isfinite(p.eta_r) && p.eta_r > 0.0) flowing.push_back(i);
  }
  if (flowing.empty()) {
    throw std::invalid_argument(fmt::format("HB fit (phi = {}, F_A = {}): no flowing rows", curve.phi, curve.F_A));
  }
  // Rule: up to and including the viscosity minimum (the yielding + shear-thinning branch).
  const auto minimum = std::min_element(flowing.begin(), flowing.end(),
                                        [&](auto a, auto b) { return curve.points[a].eta_r < curve.points[b].eta_r; });
  if (minimum == flowing.begin()) {
    throw std::invalid_argument(
        fmt::format("HB fit (phi = {}, F_A = {}): no low-stress data: the viscosity minimum is at the "
                    "lowest flowing stress, so there is no yielding/shear-thinning branch",
                    curve.phi, curve.F_A));
  }
  return std::vector<std::size_t>(flowing.begin(), std::next(minimum));
}

HerschelBulkleyFit fit_herschel_bulkley(const FlowCurve& curve, const FrictionalModel* frictional,
                                        const FitOptions& options) {
  const std::vector<std::size_t> selected = select_herschel_bulkley_points(curve);
  const std::size_t n_par = options.free_n ? 3 : 2;
  if (selected.size() <= n_par) {
    throw std::invalid_argument(
        fmt::format("HB fit (phi = {}, F_A = {}): too few points: {} below the viscosity minimum, need > {}", curve.phi,
                    curve.F_A, selected.size(), n_par));
  }
  std::vector<double> s, eta, err, eta_c;
  for (std::size_t i : selected) {
    const FlowPoint& p = curve.points[i];
    s.push_back(scaled_stress(p.stress, p.F_A));
    eta.push_back(p.eta_r);
    err.push_back(p.eta_r_err);
    const bool add_c = frictional && options.include_frictional_in_hb_fit;
    eta_c.push_back(add_c ? frictional->viscosity(curve.phi, s.back()) : 0.0);
  }
  const bool weighted = all_positive(err);

  // Start: sigma = sigma_y + K rate^(1/2) is a straight line in sqrt(rate_HB) (PRL Eq. 1).
  std::vector<double> x, y, w;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double eta_hb = eta[i] - (std::isfinite(eta_c[i]) ? eta_c[i] : 0.0);
    if (eta_hb > 0.0) {
      x.push_back(std::sqrt(s[i] / eta_hb));
      y.push_back(s[i]);
      w.push_back(1.0);
    }
  }
  const double s_min = *std::min_element(s.begin(), s.end());
  double sigma_y0 = 0.5 * s_min, K0 = 1.0;
  if (x.size() >= 2) {
    const Line line = fit_line(x, y, w);
    if (std::isfinite(line.a) && line.b > 0.0) {
      sigma_y0 = std::clamp(line.a, 0.0, 0.99 * s_min);
      K0 = line.b;
    }
  }

  NllsProblem problem;
  problem.n_data = s.size();
  problem.weighted_by_errors = weighted;
  problem.start = {sigma_y0, K0};
  if (options.free_n) problem.start.push_back(options.n);
  problem.residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    const HerschelBulkley hb{p[0], p[1], options.free_n ? p[2] : options.n};
    const bool valid = p[0] >= 0.0 && p[1] > 0.0 && hb.n > 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double model = valid ? hb.viscosity(s[i]) + eta_c[i] : 1e100;
      r[i] = (model - eta[i]) / (weighted ? err[i] : 1.0);
    }
  };
  const NllsResult result = solve_nlls(problem);
  if (!result.converged) {
    throw std::runtime_error(
        fmt::format("HB fit (phi = {}, F_A = {}) did not converge: {}", curve.phi, curve.F_A, result.message));
  }
  HerschelBulkleyFit fit;
  fit.phi = curve.phi;
  fit.F_A = curve.F_A;
  fit.sigma_y = result.params[0];
  fit.K = result.params[1];
  fit.n = options.free_n ? result.params[2] : Param{options.n, 0.0};
  fit.points = s.size();
  fit.sigma_hat_max = *std::max_element(s.begin(), s.end());
  fit.chi2 = result.chi2;
  fit.dof = result.dof;
  return fit;
}

// ---------------------------------------------------------------- phi dependence

double PhiLaw::value(double x) const {
  if (form == PhiInterpolation::divergence) {
    if (x >= phi_div.value) return std::numeric_limits<double>::infinity();
    return c.value * std::pow(phi_div.value - x, -p.value);
  }
  if (phi.empty() || x < phi.front() - 1e-12 || x > phi.back() + 1e-12) return kNaN;
  if (phi.size() == 1) return values.front();
  const auto upper = std::upper_bound(phi.begin(), phi.end(), x);
  const std::size_t j = std::clamp<std::size_t>(upper - phi.begin(), 1, phi.size() - 1);
  const double t = (x - phi[j - 1]) / (phi[j] - phi[j - 1]);
  return values[j - 1] + t * (values[j] - values[j - 1]);
}

PhiLaw fit_divergence_law(const std::vector<double>& phi, const std::vector<Param>& values,
                          std::optional<double> fixed_phi_div) {
  const std::size_t n_par = fixed_phi_div ? 2 : 3;
  if (phi.size() <= n_par) {
    throw std::invalid_argument(
        fmt::format("divergence fit: too few points: {} volume fractions, need > {}", phi.size(), n_par));
  }
  std::vector<double> ln_y, sd;
  for (const Param& v : values) {
    if (!(v.value > 0.0)) {
      throw std::invalid_argument(fmt::format("divergence fit: value {} must be > 0 (log-space fit)", v.value));
    }
    ln_y.push_back(std::log(v.value));
    sd.push_back(v.stderr_ / v.value);  // sd of ln y
  }
  const bool weighted = all_positive(sd);
  const double phi_max = *std::max_element(phi.begin(), phi.end());

  // ln y = ln c - p ln(phi_div - phi): linear in (ln c, p) at fixed phi_div; scan phi_div for
  // the start value, then refine all parameters by non-linear least squares.
  auto line_at = [&](double phi_div) {
    std::vector<double> x, w;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      x.push_back(std::log(phi_div - phi[i]));
      w.push_back(weighted ? 1.0 / (sd[i] * sd[i]) : 1.0);
    }
    return fit_line(x, ln_y, w);
  };
  double best_div = fixed_phi_div.value_or(phi_max + 0.01);
  if (!fixed_phi_div) {
    double best_chi2 = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 400; ++k) {
      const double candidate = phi_max + 1e-4 * std::pow(3000.0, k / 400.0);  // up to +0.3
      const Line line = line_at(candidate);
      if (line.chi2 < best_chi2 && line.b < 0.0) {
        best_chi2 = line.chi2;
        best_div = candidate;
      }
    }
  }
  const Line start = line_at(best_div);

  NllsProblem problem;
  problem.n_data = phi.size();
  problem.weighted_by_errors = weighted;
  problem.start = {start.a, -start.b};
  if (!fixed_phi_div) problem.start.push_back(best_div);
  problem.residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    const double div = fixed_phi_div ? *fixed_phi_div : p[2];
    for (std::size_t i = 0; i < phi.size(); ++i) {
      const double gap = div - phi[i];
      const double model = gap > 0.0 ? p[0] - p[1] * std::log(gap) : 1e100;
      r[i] = (model - ln_y[i]) / (weighted ? sd[i] : 1.0);
    }
  };
  const NllsResult result = solve_nlls(problem);
  PhiLaw law;
  law.form = PhiInterpolation::divergence;
  law.phi = phi;
  for (const Param& v : values) law.values.push_back(v.value);
  law.c.value = std::exp(result.params[0].value);
  law.c.stderr_ = law.c.value * result.params[0].stderr_;
  law.p = result.params[1];
  law.phi_div = fixed_phi_div ? Param{*fixed_phi_div, 0.0} : result.params[2];
  // A divergence the data do not show: y not rising towards a phi just above the data (the
  // scanned range, up to phi_max + 0.3), or parameters without finite errors.
  const bool diverges = law.p.value > 0.0 && law.phi_div.value > phi_max && law.phi_div.value <= phi_max + 0.3 &&
                        std::isfinite(law.p.stderr_) && std::isfinite(law.phi_div.stderr_) &&
                        std::isfinite(law.c.stderr_);
  if (!diverges) {
    throw std::domain_error(fmt::format(
        "divergence fit: the values do not diverge just above phi = {:.4g} (fitted phi_div = {:.4g}, p = {:.3g}): "
        "they do not rise steadily with phi",
        phi_max, law.phi_div.value, law.p.value));
  }
  return law;
}

// ---------------------------------------------------------------- whole table

FitReport fit_table(const std::vector<FlowPoint>& points, const FitOptions& options) {
  if (points.empty()) throw std::invalid_argument("fit: the table has no rows");
  FitReport report;
  report.options = options;
  const bool has_noncohesive = std::any_of(points.begin(), points.end(),
                                           [](const FlowPoint& p) { return p.F_A == 0.0 && p.flowing(); });
  if (has_noncohesive) {
    report.frictional = options.procedure == FrictionalProcedure::singh2018
                            ? fit_frictional_singh2018(points, options.f_form, options.limit_stress_ratio)
                            : fit_frictional(points, options.f_form);
  }
  std::optional<FrictionalModel> frictional;
  if (report.frictional) frictional = report.frictional->model();

  for (const FlowCurve& curve : group_flow_curves(points)) {
    if (curve.F_A == 0.0) continue;  // non-cohesive: eta = eta_C, no HB part
    try {
      report.herschel_bulkley.push_back(fit_herschel_bulkley(curve, frictional ? &*frictional : nullptr, options));
    } catch (const std::exception& error) {
      if (!options.skip_ill_posed_curves) throw;
      report.skipped.push_back(error.what());
    }
  }
  if (!report.frictional && report.herschel_bulkley.empty()) {
    throw std::invalid_argument("fit: nothing to fit (no flowing F_A = 0 rows, no HB curves)");
  }
  return report;
}

AttractionModel build_attraction_model(const FitReport& report, double F_A, PhiInterpolation form) {
  if (!report.frictional) {
    throw std::invalid_argument("model: the fit has no frictional part (needs F_A = 0 data)");
  }
  AttractionModel model;
  model.F_A = F_A;
  model.frictional = report.frictional->model();
  std::vector<HerschelBulkleyFit> fits;
  for (const auto& fit : report.herschel_bulkley) {
    if (std::abs(fit.F_A - F_A) < 1e-9) fits.push_back(fit);
  }
  if (F_A == 0.0 && fits.empty()) return model;  // eta = eta_C
  if (fits.empty()) {
    throw std::invalid_argument(fmt::format("model: no Herschel-Bulkley fits at F_A = {}", F_A));
  }
  std::sort(fits.begin(), fits.end(), [](const auto& a, const auto& b) { return a.phi < b.phi; });
  std::vector<double> phi;
  std::vector<Param> sigma_y, K;
  for (const auto& fit : fits) {
    phi.push_back(fit.phi);
    sigma_y.push_back(fit.sigma_y);
    K.push_back(fit.K);
  }
  model.has_hb = true;
  model.n = fits.front().n.value;
  const bool divergence = form == PhiInterpolation::divergence && fits.size() >= 4 &&
                          std::all_of(fits.begin(), fits.end(),
                                      [](const auto& f) { return f.sigma_y.value > 0.0 && f.K.value > 0.0; });
  bool diverged = false;
  if (divergence) {
    try {
      model.sigma_y = fit_divergence_law(phi, sigma_y);
      model.K = fit_divergence_law(phi, K, model.sigma_y.phi_div.value);
      diverged = true;
    } catch (const std::domain_error& e) {
      model.note = std::string(e.what()) + "; piecewise-linear law used instead";
    }
  }
  if (!diverged) {
    model.sigma_y = PhiLaw{};
    model.K = PhiLaw{};
    for (PhiLaw* law : {&model.sigma_y, &model.K}) {
      law->form = PhiInterpolation::piecewise_linear;
      law->phi = phi;
    }
    for (const auto& fit : fits) {
      model.sigma_y.values.push_back(fit.sigma_y.value);
      model.K.values.push_back(fit.K.value);
    }
  }
  return model;
}

FlowModel AttractionModel::at(double phi) const {
  FlowModel flow;
  flow.frictional = frictional;
  flow.has_hb = has_hb;
  if (has_hb) flow.hb = HerschelBulkley{sigma_y.value(phi), K.value(phi), n};
  return flow;
}

}  // namespace jamflow::model
