// Constitutive model of Singh, Pednekar, Chun, Denn, Morris (PRL 2019): a Herschel-Bulkley
// part for yielding and shear thinning plus the Wyart-Cates frictional part of Singh et al.
// (J. Rheol. 2018), superposed as eta_r = eta_HB + eta_C (PRL Eq. 4). All stresses here are
// the scaled stress sigma_hat = sigma / sigma0^RA (PRL, "Constitutive model"); see docs/model.md.
#pragma once

#include <string>

namespace jamflow::model {

// sigma_hat = sigma / sigma0^RA with sigma0^RA = (F_A + F_R(0)) / (6 pi a^2) (PRL, Fig. 2 caption).
// In jamflow units the stress is sigma/sigma0, sigma0 = F0/(6 pi a^2), F_A is in F0 and F_R(0) = 1,
// hence sigma_hat = (sigma/sigma0) / (1 + F_A).
double scaled_stress(double stress_over_sigma0, double attraction);
// Inverse of scaled_stress.
double unscaled_stress(double sigma_hat, double attraction);
// rate_hat = sigma_hat / eta_r, the shear rate in units of sigma0^RA/eta0 (PRL Eq. 1 context).
double scaled_rate(double sigma_hat, double eta_r);

// Herschel-Bulkley law sigma_hat = sigma_y + K rate_hat^n (PRL Eq. 1).
struct HerschelBulkley {
  double sigma_y = 0.0;  // scaled yield stress, >= 0
  double K = 1.0;        // consistency index, > 0
  double n = 0.5;        // power-law exponent, > 0

  // Throws std::invalid_argument naming the offending field.
  void validate() const;
  // Stress from rate, PRL Eq. 1.
  double stress(double rate_hat) const;
  // Rate from stress: rate_hat = ((sigma - sigma_y)/K)^(1/n); 0 for sigma <= sigma_y.
  double rate(double sigma_hat) const;
  // eta_HB = sigma / rate; for n = 1/2 this is K^2 sigma_y/(sigma-sigma_y)^2 + K^2/(sigma-sigma_y)
  // (PRL Eq. 2). Infinite for sigma <= sigma_y (unyielded).
  double viscosity(double sigma_hat) const;
  // d ln eta_HB / d ln sigma = 1 - (1/n) sigma/(sigma - sigma_y)  (from eta = sigma rate^-1).
  double log_slope(double sigma_hat) const;
};

// Fraction of frictional contacts f(sigma_hat) in [0, 1].
enum class FrictionForm {
  stretched,    // f = exp(-(sigma*/sigma)^beta)  (Mari et al. 2014 / Singh et al. 2018 form)
  wyart_cates,  // f = 1 - exp(-sigma/sigma*)     (Wyart & Cates, PRL 112, 098302 (2014))
};
std::string to_string(FrictionForm form);
// Parses "stretched" or "wyart_cates"; throws std::invalid_argument otherwise.
FrictionForm friction_form_from_string(const std::string& name);

struct FrictionFraction {
  FrictionForm form = FrictionForm::stretched;
  double sigma_star = 0.3;  // onset stress in sigma_hat units, > 0
  double beta = 1.0;        // stretching exponent (stretched form only), > 0

  void validate() const;
  double value(double sigma_hat) const;
  double derivative(double sigma_hat) const;  // df/dsigma_hat
};

// Frictional (Wyart-Cates) viscosity, Singh et al. 2018 as quoted in PRL Eq. 3:
// eta_C = alpha_m (phi_m - phi)^-2, phi_m = phi_J^mu f + phi_J^0 (1-f), alpha_m = alpha^mu f + alpha^0 (1-f).
struct FrictionalModel {
  double phi_J0 = 0.64;    // frictionless jamming fraction
  double phi_Jmu = 0.585;  // frictional jamming fraction (mu = 1: PRL, 0.585)
  double alpha0 = 1.0;
  double alpha_mu = 1.0;
  FrictionFraction f;

  void validate() const;
  double phi_m(double sigma_hat) const;
  double alpha_m(double sigma_hat) const;
  // Infinite when phi >= phi_m(sigma) (shear jammed).
  double viscosity(double phi, double sigma_hat) const;
  // d ln eta_C / d ln sigma = sigma [alpha_m'/alpha_m + 2 phi_m'/(phi_m - phi)].
  double log_slope(double phi, double sigma_hat) const;
};

// The full model at one (phi, F_A): eta_r = eta_HB + eta_C (PRL Eq. 4).
struct FlowModel {
  HerschelBulkley hb;
  bool has_hb = true;  // false: eta_HB = 0 (non-cohesive, non-Brownian suspension)
  FrictionalModel frictional;

  double viscosity(double phi, double sigma_hat) const;
  double rate(double phi, double sigma_hat) const;  // sigma_hat / eta_r
  // d ln eta_r / d ln sigma, analytic; d rate/d sigma = 0 exactly where it equals 1.
  double log_slope(double phi, double sigma_hat) const;
  // d rate_hat / d sigma_hat = (1 - log_slope) / eta_r, analytic.
  double rate_derivative(double phi, double sigma_hat) const;
};

// Brownian extension (PRL Supplemental Material): stresses rescaled by the onset stress
// sigma_on = 5 kT/a^3 + 0.01 F0/a^2; the HB part with sigma_y = 0 and K (1.2 at phi = 0.5 in the
// paper's Fig. S6), the frictional part with f in units of sigma_on.
double brownian_onset_stress(double kT_over_a3, double F0_over_a2);
FlowModel brownian_model(const FrictionalModel& frictional, double K = 1.2);

}  // namespace jamflow::model
