// The flow-curve table: one row per steady-state run (written by `collect`, read by `fit`).
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace jamflow::model {

// Row states written by the simulation; only "flowing" rows enter the fits.
inline constexpr const char* kStateFlowing = "flowing";
inline constexpr const char* kStateUnyielded = "unyielded";
inline constexpr const char* kStateShearJammed = "shear_jammed";
bool is_known_state(const std::string& state);

// Units: stress in sigma0 = F0/(6 pi a^2), rates in gamma_dot0 = sigma0/eta0, F_A in F0
// (docs/conventions.md). Missing numbers are NaN.
struct FlowPoint {
  double phi = 0.0;
  double F_A = 0.0;
  double N = 0.0;
  double stress = 0.0;
  double shear_rate = 0.0, shear_rate_err = 0.0;
  double eta_r = 0.0, eta_r_err = 0.0;
  double N1 = 0.0, N1_err = 0.0;
  double N2 = 0.0, N2_err = 0.0;
  double frictional_fraction = 0.0, frictional_fraction_err = 0.0;
  /// Viscosity of each stress contribution, by its name in the run's outputs (summary.json
  /// eta_contributions.<name>.mean; table column eta_<name>, eta_hydro for "hydrodynamic").
  std::map<std::string, double> contributions;
  std::string state = kStateFlowing;
  std::string run_dir;

  bool flowing() const { return state == kStateFlowing; }
  /// contributions[name], NaN if the point has none of that name.
  double contribution(const std::string& name) const;
};

// Column order of the table for points with the standard contributions (hydrodynamic,
// contact, repulsion, attraction): what collect writes for jamflow's own runs.
const std::vector<std::string>& flow_table_columns();
// The columns for these points: the standard ones, with a column eta_<name> for every further
// contribution name (sorted) before "state".
std::vector<std::string> flow_table_columns(const std::vector<FlowPoint>& points);
// The table column of a contribution: eta_<name> ("eta_hydro" for "hydrodynamic").
std::string contribution_column(const std::string& name);

// Reads a comma-separated table with a header line. Required columns: phi, F_A, stress, eta_r,
// eta_r_err, frictional_fraction, state; the others of flow_table_columns() are optional (NaN),
// and every further eta_<name> column is read as contribution <name>.
// Throws jamflow::InputError naming the file, line and column on malformed input and on
// values no run produces (phi outside (0, 1), F_A < 0, a non-finite stress, an infinite
// value, a flowing row without a positive eta_r).
std::vector<FlowPoint> read_flow_table(const std::string& path);
std::vector<FlowPoint> read_flow_table(std::istream& in, const std::string& source_name);
void write_flow_table(const std::vector<FlowPoint>& points, std::ostream& out);

// Rows grouped by (phi, F_A) (equal to 1e-9), each group sorted by stress.
struct FlowCurve {
  double phi = 0.0;
  double F_A = 0.0;
  std::vector<FlowPoint> points;
};
std::vector<FlowCurve> group_flow_curves(const std::vector<FlowPoint>& points);

}  // namespace jamflow::model
