#include "jamflow/model/constitutive.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace jamflow::model {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("{} = {} must be finite and > 0", name, value));
  }
}

}  // namespace

double scaled_stress(double stress_over_sigma0, double attraction) {
  if (!(attraction >= 0.0)) {
    throw std::invalid_argument(fmt::format("F_A = {} must be >= 0", attraction));
  }
  // PRL: sigma0^RA = (F_A(0) + F_R(0))/(6 pi a^2); with F_R(0) = F0 = 1 this is (1 + F_A) sigma0.
  return stress_over_sigma0 / (1.0 + attraction);
}

double unscaled_stress(double sigma_hat, double attraction) { return sigma_hat * (1.0 + attraction); }

double scaled_rate(double sigma_hat, double eta_r) { return sigma_hat / eta_r; }

// ---------------------------------------------------------------- Herschel-Bulkley

void HerschelBulkley::validate() const {
  if (!(sigma_y >= 0.0) || !std::isfinite(sigma_y)) {
    throw std::invalid_argument(fmt::format("sigma_y = {} must be finite and >= 0", sigma_y));
  }
  require_positive(K, "K");
  require_positive(n, "n");
}

double HerschelBulkley::stress(double rate_hat) const {
  return sigma_y + K * std::pow(rate_hat, n);  // PRL Eq. 1
}

double HerschelBulkley::rate(double sigma_hat) const {
  if (sigma_hat <= sigma_y) return 0.0;
  return std::pow((sigma_hat - sigma_y) / K, 1.0 / n);  // PRL Eq. 1 inverted
}

double HerschelBulkley::viscosity(double sigma_hat) const {
  if (sigma_hat <= sigma_y) return kInf;
  const double excess = sigma_hat - sigma_y;
  if (n == 0.5) {
    // PRL Eq. 2, the recast of Eq. 1 for n = 1/2.
    return K * K * sigma_y / (excess * excess) + K * K / excess;
  }
  return sigma_hat / rate(sigma_hat);
}

double HerschelBulkley::log_slope(double sigma_hat) const {
  if (sigma_hat <= sigma_y) return -kInf;
  // ln eta = ln sigma - (1/n) ln((sigma - sigma_y)/K)
  return 1.0 - sigma_hat / (n * (sigma_hat - sigma_y));
}

// ---------------------------------------------------------------- f(sigma)

std::string to_string(FrictionForm form) { return form == FrictionForm::stretched ? "stretched" : "wyart_cates"; }

FrictionForm friction_form_from_string(const std::string& name) {
  if (name == "stretched") return FrictionForm::stretched;
  if (name == "wyart_cates") return FrictionForm::wyart_cates;
  throw std::invalid_argument(fmt::format("f form '{}' unknown; allowed: stretched, wyart_cates", name));
}

void FrictionFraction::validate() const {
  require_positive(sigma_star, "sigma_star");
  if (form == FrictionForm::stretched) require_positive(beta, "beta");
}

double FrictionFraction::value(double sigma_hat) const {
  if (sigma_hat <= 0.0) return 0.0;
  if (form == FrictionForm::stretched) {
    return std::exp(-std::pow(sigma_star / sigma_hat, beta));  // Mari 2014 / Singh 2018 form
  }
  return -std::expm1(-sigma_hat / sigma_star);  // Wyart & Cates 2014
}

double FrictionFraction::derivative(double sigma_hat) const {
  if (sigma_hat <= 0.0) return 0.0;
  if (form == FrictionForm::stretched) {
    const double x = std::pow(sigma_star / sigma_hat, beta);
    return std::exp(-x) * beta * x / sigma_hat;
  }
  return std::exp(-sigma_hat / sigma_star) / sigma_star;
}

// ---------------------------------------------------------------- frictional part

void FrictionalModel::validate() const {
  require_positive(phi_J0, "phi_J_0");
  require_positive(phi_Jmu, "phi_J_mu");
  require_positive(alpha0, "alpha_0");
  require_positive(alpha_mu, "alpha_mu");
  if (phi_J0 >= 1.0 || phi_Jmu >= 1.0) {
    throw std::invalid_argument(fmt::format("phi_J_0 = {}, phi_J_mu = {} must be < 1", phi_J0, phi_Jmu));
  }
  f.validate();
}

double FrictionalModel::phi_m(double sigma_hat) const {
  const double fr = f.value(sigma_hat);
  return phi_Jmu * fr + phi_J0 * (1.0 - fr);  // PRL Eq. 3b
}

double FrictionalModel::alpha_m(double sigma_hat) const {
  const double fr = f.value(sigma_hat);
  return alpha_mu * fr + alpha0 * (1.0 - fr);  // PRL Eq. 3c
}

double FrictionalModel::viscosity(double phi, double sigma_hat) const {
  const double gap = phi_m(sigma_hat) - phi;
  if (gap <= 0.0) return kInf;
  return alpha_m(sigma_hat) / (gap * gap);  // PRL Eq. 3a
}

double FrictionalModel::log_slope(double phi, double sigma_hat) const {
  const double gap = phi_m(sigma_hat) - phi;
  if (gap <= 0.0) return kInf;
  const double df = f.derivative(sigma_hat);
  const double dalpha = (alpha_mu - alpha0) * df;
  const double dphi_m = (phi_Jmu - phi_J0) * df;
  return sigma_hat * (dalpha / alpha_m(sigma_hat) - 2.0 * dphi_m / gap);
}

// ---------------------------------------------------------------- superposition

double FlowModel::viscosity(double phi, double sigma_hat) const {
  const double hb_part = has_hb ? hb.viscosity(sigma_hat) : 0.0;
  return hb_part + frictional.viscosity(phi, sigma_hat);  // PRL Eq. 4
}

double FlowModel::rate(double phi, double sigma_hat) const {
  const double eta = viscosity(phi, sigma_hat);
  return std::isfinite(eta) ? sigma_hat / eta : 0.0;
}

double FlowModel::log_slope(double phi, double sigma_hat) const {
  const double eta_c = frictional.viscosity(phi, sigma_hat);
  const double slope_c = frictional.log_slope(phi, sigma_hat);
  if (!has_hb) return slope_c;
  const double eta_hb = hb.viscosity(sigma_hat);
  if (!std::isfinite(eta_hb)) return -kInf;
  if (!std::isfinite(eta_c)) return kInf;
  // d ln(a+b) = (a d ln a + b d ln b)/(a+b)
  return (eta_hb * hb.log_slope(sigma_hat) + eta_c * slope_c) / (eta_hb + eta_c);
}

double FlowModel::rate_derivative(double phi, double sigma_hat) const {
  // rate = sigma/eta  =>  d rate/d sigma = (1 - d ln eta/d ln sigma)/eta
  const double eta = viscosity(phi, sigma_hat);
  if (!std::isfinite(eta)) return 0.0;
  return (1.0 - log_slope(phi, sigma_hat)) / eta;
}

// ---------------------------------------------------------------- Brownian extension

double brownian_onset_stress(double kT_over_a3, double F0_over_a2) {
  // PRL Supplemental Material, Fig. S6: sigma_on = 5 kT/a^3 + 0.01 F0/a^2.
  return 5.0 * kT_over_a3 + 0.01 * F0_over_a2;
}

FlowModel brownian_model(const FrictionalModel& frictional, double K) {
  FlowModel model;
  model.hb = HerschelBulkley{0.0, K, 0.5};  // sigma_y = 0: Brownian shear thinning only
  model.has_hb = true;
  model.frictional = frictional;
  model.hb.validate();
  model.frictional.validate();
  return model;
}

}  // namespace jamflow::model
