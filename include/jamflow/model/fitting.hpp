// Fits of the constitutive model to flow-curve tables (docs/model.md, "Fit rules").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jamflow/model/constitutive.hpp"
#include "jamflow/model/flow_table.hpp"
#include "jamflow/model/nlls.hpp"

namespace jamflow::model {

// How sigma_y(phi) and K(phi) are interpolated between the fitted volume fractions.
enum class PhiInterpolation {
  divergence,        // sigma_y = c (phi_y^m - phi)^-p; K = c_K (phi_y^m - phi)^-p_K (same phi_y^m)
  piecewise_linear,  // linear between fitted phi, NaN outside [phi_min, phi_max]
};
std::string to_string(PhiInterpolation form);
PhiInterpolation phi_interpolation_from_string(const std::string& name);

// How the frictional part is fitted (docs/model.md, section 2, "Frictional procedures").
enum class FrictionalProcedure {
  jamflow,    // f(sigma) fitted to the measured frictional_fraction, then phi_J, alpha with f fixed
  singh2018,  // phi_J^0, phi_J^mu from the eta^-1/2 limit lines; alpha, sigma*, beta fitted to eta_r
};
std::string to_string(FrictionalProcedure procedure);
// Parses "jamflow" or "singh2018"; throws std::invalid_argument otherwise.
FrictionalProcedure frictional_procedure_from_string(const std::string& name);

struct FitOptions {
  FrictionForm f_form = FrictionForm::stretched;
  FrictionalProcedure procedure = FrictionalProcedure::jamflow;
  // singh2018: a curve's highest-stress flowing row is a frictional-limit row only if its stress
  // is >= limit_stress_ratio x the largest flowing F_A = 0 stress of the table.
  double limit_stress_ratio = 0.3;
  bool free_n = false;  // fit the HB exponent n too
  double n = 0.5;       // fixed HB exponent when free_n is false (PRL: 0.5)
  // true: the HB fit models eta_r = eta_HB + eta_C with eta_C fixed from the frictional fit
  // (consistent with PRL Eq. 4); false: eta_r = eta_HB alone, as the PRL text literally says.
  bool include_frictional_in_hb_fit = true;
  PhiInterpolation interpolation = PhiInterpolation::divergence;
  bool skip_ill_posed_curves = false;  // skip (and report) HB curves that cannot be fitted
  int curve_points = 120;              // points per prediction curve
};

struct FrictionFractionFit {
  FrictionForm form = FrictionForm::stretched;
  Param sigma_star, beta;  // beta unused (0) for wyart_cates
  std::size_t points = 0;
  double chi2 = 0.0;
  std::size_t dof = 0;
  FrictionFraction model() const;
};

// One jamming limit: eta_r^-1/2 = (phi_J - phi)/sqrt(alpha), a straight line in phi
// (docs/model.md, section 2, "Frictional procedures").
struct JammingLimitFit {
  Param phi_J, alpha;
  std::vector<double> phi, sigma_hat;  // the rows of the line
  double chi2 = 0.0;
  std::size_t dof = 0;
};

struct FrictionalFit {
  Param phi_J0, phi_Jmu, alpha0, alpha_mu;
  FrictionFractionFit f;
  std::size_t points = 0;
  double chi2 = 0.0;
  std::size_t dof = 0;
  FrictionalProcedure procedure = FrictionalProcedure::jamflow;
  std::optional<JammingLimitFit> frictionless_limit, frictional_limit;  // singh2018 only
  FrictionalModel model() const;
};

struct HerschelBulkleyFit {
  double phi = 0.0;
  double F_A = 0.0;
  Param sigma_y, K, n;  // sigma_y in sigma_hat units; n.stderr_ = 0 when n is fixed
  std::size_t points = 0;
  double sigma_hat_max = 0.0;  // largest scaled stress that entered the fit
  double chi2 = 0.0;
  std::size_t dof = 0;
  HerschelBulkley model() const;
};

// f(sigma_hat) fitted to measured frictional fractions (weights 1/err^2 when all err > 0).
FrictionFractionFit fit_friction_fraction(const std::vector<double>& sigma_hat, const std::vector<double>& f,
                                          const std::vector<double>& f_err, FrictionForm form);

// Frictional part from the non-cohesive (F_A = 0) flowing rows: f first, then phi_J^0,
// phi_J^mu, alpha^0, alpha^mu with f fixed. Needs >= 2 distinct phi and >= 5 rows.
FrictionalFit fit_frictional(const std::vector<FlowPoint>& points, FrictionForm form);

// The rows of the two jamming limits (singh2018), per F_A = 0 curve with >= 2 flowing rows:
// frictionless, the viscosity minimum (the low-stress plateau); frictional, the highest-stress
// flowing row unless it is the minimum, the curve has a shear-jammed row at a higher stress or its
// stress is below limit_stress_ratio x the table's largest flowing F_A = 0 stress; branch, the
// flowing rows the frictional model describes, i.e. all but those below the minimum that lie
// significantly above it (the repulsive branch). `points`: the whole table (docs/model.md,
// section 2, "Frictional procedures").
struct JammingLimitRows {
  std::vector<FlowPoint> frictionless, frictional, branch;
};
JammingLimitRows select_jamming_limit_rows(const std::vector<FlowPoint>& points, double limit_stress_ratio);

// Weighted straight line eta_r^-1/2 against phi through `rows` (weights from eta_r_err when all
// are > 0); `name` names the limit in messages. Needs >= 2 distinct phi and a falling line.
JammingLimitFit fit_jamming_limit(const std::vector<FlowPoint>& rows, const std::string& name);

// The frictional part as Singh et al. (2018) obtain it: phi_J^0, alpha^0 and phi_J^mu, alpha^mu
// from the two limit lines, then alpha^0, alpha^mu and f's sigma*, beta fitted to the eta_r^-1/2
// of the branch rows (JammingLimitRows::branch) with phi_J^0, phi_J^mu fixed. The measured frictional_fraction is not
// used.
FrictionalFit fit_frictional_singh2018(const std::vector<FlowPoint>& points, FrictionForm form,
                                       double limit_stress_ratio);

// Indices (into curve.points) of the rows that enter the HB fit: flowing rows with stress up to
// and including the viscosity minimum of the flowing rows. Throws when the minimum is the
// lowest-stress flowing row (no yielding/shear-thinning data).
std::vector<std::size_t> select_herschel_bulkley_points(const FlowCurve& curve);

// HB fit of one flow curve (F_A > 0). `frictional` is added as a fixed term when given and
// options.include_frictional_in_hb_fit is true.
HerschelBulkleyFit fit_herschel_bulkley(const FlowCurve& curve, const FrictionalModel* frictional,
                                        const FitOptions& options);

// sigma_y(phi) or K(phi) at one F_A.
struct PhiLaw {
  PhiInterpolation form = PhiInterpolation::piecewise_linear;
  std::vector<double> phi, values;  // the fitted points (piecewise form, and for reference)
  Param c, phi_div, p;              // divergence form
  double value(double phi) const;
};

// Everything needed to predict eta_r(phi, sigma_hat) at one F_A.
struct AttractionModel {
  double F_A = 0.0;
  bool has_hb = false;  // false at F_A = 0 (no HB fits): eta = eta_C
  double n = 0.5;
  PhiLaw sigma_y, K;
  FrictionalModel frictional;
  std::string note;  // why the piecewise-linear law replaced the requested divergence law, if it did
  FlowModel at(double phi) const;
};

// Divergence fit y = c (phi_div - phi)^-p in log space (weights from the stderrs when all > 0);
// phi_div fixed when `fixed_phi_div` is given. Needs > number of free parameters points.
// Throws std::domain_error when the values show no divergence (p <= 0, phi_div not within 0.3
// above the largest phi, or parameter errors not finite); build_attraction_model then falls
// back to the piecewise-linear law and says why in AttractionModel::note.
PhiLaw fit_divergence_law(const std::vector<double>& phi, const std::vector<Param>& values,
                          std::optional<double> fixed_phi_div = std::nullopt);

struct FitReport {
  std::optional<FrictionalFit> frictional;
  std::vector<HerschelBulkleyFit> herschel_bulkley;
  std::vector<std::string> skipped;  // one-line reasons for curves left out
  FitOptions options;
};

// The whole table: frictional part from F_A = 0 rows (if any), HB for every F_A > 0 curve.
// Throws std::invalid_argument with a one-line message on ill-posed input.
FitReport fit_table(const std::vector<FlowPoint>& points, const FitOptions& options);

// sigma_y(phi), K(phi) from the HB fits at F_A (within 1e-9) with the frictional part.
// Divergence form needs >= 4 fitted phi; with fewer the piecewise-linear form is used.
AttractionModel build_attraction_model(const FitReport& report, double F_A, PhiInterpolation form);

}  // namespace jamflow::model
