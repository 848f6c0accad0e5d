// Synthetic flow-curve tables generated from the constitutive model itself plus Gaussian noise
// (fixed seed), for the fit-recovery tests.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "jamflow/model/constitutive.hpp"
#include "jamflow/model/flow_table.hpp"

namespace jamflow::model::testing {

struct TruthSet {
  FrictionalModel frictional{0.645, 0.585, 0.9, 1.3, FrictionFraction{FrictionForm::stretched, 0.3, 1.2}};
  // sigma_y(phi) = c (phi_ym - phi)^-p, K(phi) = cK (phi_ym - phi)^-pK at F_A = 0.3
  double phi_ym = 0.635, c = 0.002, p = 1.0, cK = 0.5, pK = 0.5;
  double F_A = 0.3;
  double sigma_y(double phi) const { return c * std::pow(phi_ym - phi, -p); }
  double K(double phi) const { return cK * std::pow(phi_ym - phi, -pK); }
};

inline double log_space(double lo, double hi, int i, int n) {
  return lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
}

// One row at scaled stress s; state from the model; relative noise on eta and absolute on f.
inline FlowPoint synthetic_row(const FlowModel& model, double phi, double F_A, double s, std::mt19937& rng,
                               double eta_noise, double f_noise) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  FlowPoint p;
  p.phi = phi;
  p.F_A = F_A;
  p.N = 500;
  p.stress = unscaled_stress(s, F_A);
  const double eta = model.viscosity(phi, s);
  const double f = model.frictional.f.value(s);
  p.frictional_fraction = f + f_noise * gauss(rng);
  p.frictional_fraction_err = f_noise;
  if (!std::isfinite(eta)) {
    p.state = (model.has_hb && s <= model.hb.sigma_y) ? kStateUnyielded : kStateShearJammed;
    p.eta_r = std::nan("");
    p.eta_r_err = std::nan("");
    return p;
  }
  p.eta_r = eta * (1.0 + eta_noise * gauss(rng));
  p.eta_r_err = eta_noise * eta;
  p.shear_rate = p.stress / p.eta_r;
  return p;
}

inline std::vector<FlowPoint> synthetic_table(const TruthSet& t, unsigned seed = 12345, double eta_noise = 0.02,
                                              double f_noise = 0.01) {
  std::mt19937 rng(seed);
  std::vector<FlowPoint> rows;
  FlowModel noncohesive;
  noncohesive.has_hb = false;
  noncohesive.frictional = t.frictional;
  for (double phi : {0.50, 0.53, 0.55, 0.57, 0.58}) {
    for (int i = 0; i < 16; ++i) {
      rows.push_back(synthetic_row(noncohesive, phi, 0.0, log_space(0.01, 100.0, i, 16), rng, eta_noise, f_noise));
    }
  }
  for (double phi : {0.52, 0.54, 0.56, 0.58, 0.60}) {
    FlowModel cohesive;
    cohesive.frictional = t.frictional;
    cohesive.hb = HerschelBulkley{t.sigma_y(phi), t.K(phi), 0.5};
    const double sy = t.sigma_y(phi);
    rows.push_back(synthetic_row(cohesive, phi, t.F_A, 0.5 * sy, rng, eta_noise, f_noise));
    for (int i = 0; i < 22; ++i) {
      rows.push_back(synthetic_row(cohesive, phi, t.F_A, log_space(1.05 * sy, 100.0, i, 22), rng, eta_noise, f_noise));
    }
  }
  return rows;
}

}  // namespace jamflow::model::testing
