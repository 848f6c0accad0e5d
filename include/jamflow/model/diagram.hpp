// Flow-state diagram in the (phi, sigma_hat) plane at one F_A (PRL Fig. 4; docs/model.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "jamflow/model/constitutive.hpp"
#include "jamflow/model/fitting.hpp"
#include "jamflow/model/flow_table.hpp"

namespace jamflow::model {

struct DiagramOptions {
  double phi_min = 0.45;
  double phi_max = 0.0;  // <= 0: up to phi_J^0
  int phi_points = 241;
  double sigma_hat_min = 1e-4;
  double sigma_hat_max = 1e4;
  int sigma_points = 801;  // log grid used to bracket roots of d rate/d sigma
  // Point classification thresholds on the measured d ln eta_r / d ln sigma (see classify_points).
  double flat_tolerance = 0.1;
  double dst_slope = 0.9;
  std::string table_csv;  // optional: simulated points to classify (same F_A only)
  void validate() const;
};

// Stresses where d rate/d sigma = 0 (d ln eta/d ln sigma = 1) on the flowing range
// sigma_y < sigma, phi < phi_m(sigma), found by bracketing on a log grid and bisection.
std::vector<double> dst_stresses(const FlowModel& model, double phi, const DiagramOptions& options);
// max over the flowing range of d ln eta / d ln sigma (-inf if nothing flows).
double max_log_slope(const FlowModel& model, double phi, const DiagramOptions& options);
// sigma_sj(phi): phi_m(sigma_sj) = phi for phi_J^mu < phi < phi_J^0; NaN otherwise.
double shear_jamming_stress(const FrictionalModel& frictional, double phi, const DiagramOptions& options);

struct DstLinePoint {
  double phi = 0.0;
  double sigma_hat_low = 0.0;   // d rate/d sigma turns negative
  double sigma_hat_high = 0.0;  // d rate/d sigma back to positive (NaN: jams first)
};

struct StateDiagram {
  double F_A = 0.0;
  double phi_J0 = 0.0, phi_Jmu = 0.0;
  double phi_y_m = 0.0;                                 // divergence of sigma_y(phi) (NaN for piecewise-linear laws)
  double phi_flow_max = 0.0;                            // largest phi with a flowing window (sigma_y < sigma_sj)
  double phi_C = 0.0;                                   // smallest phi where d rate/d sigma = 0 has a solution
  std::vector<std::pair<double, double>> yield_line;    // (phi, sigma_y)
  std::vector<std::pair<double, double>> jamming_line;  // (sigma_hat, phi_m)
  std::vector<std::pair<double, double>> shear_jamming_line;  // (phi, sigma_sj)
  std::vector<DstLinePoint> dst_line;
};

StateDiagram compute_state_diagram(const AttractionModel& model, const DiagramOptions& options);

// Point classes (docs/model.md): "unyielded", "shear_jammed" (from the state column), and for
// flowing rows by the local slope s = d ln eta_r/d ln sigma of their own flow curve:
// s <= -tol "shear_thinning"; |s| < tol "thickened" above the curve's viscosity minimum, else
// "newtonian"; tol <= s < dst_slope "cst"; s >= dst_slope "dst_jammed" when the curve has a
// shear_jammed row at higher stress or phi > phi_J^mu, else "dst_flowing".
struct ClassifiedPoint {
  double phi = 0.0, F_A = 0.0, sigma_hat = 0.0, eta_r = 0.0, slope = 0.0;
  std::string state, cls;
};
std::vector<ClassifiedPoint> classify_points(const std::vector<FlowPoint>& points, double phi_Jmu,
                                             const DiagramOptions& options);

}  // namespace jamflow::model
