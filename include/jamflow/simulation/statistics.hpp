#pragma once
// The rheology time series (one row per output interval) and its steady-state average:
// the transient is discarded, the rest is cut into blocks, and each quantity's error bar
// is the standard error of its block means (docs/flow-states.md, "Statistics").
#include <string>
#include <vector>

#include "jamflow/io/atomic_file.hpp"

namespace jamflow::simulation {

struct RheologyRow {
  double strain = 0, time = 0, rate = 0, stress = 0, eta_r = 0;
  double eta_hydrodynamic = 0, eta_contact = 0, eta_repulsion = 0, eta_attraction = 0;
  double N1 = 0, N2 = 0, pressure = 0;
  double contacts_per_particle = 0, frictional_fraction = 0, min_gap = 0, max_overlap = 0;
  double dt = 0, cg_iterations = 0, kn = 0;
};

std::vector<std::string> rheology_header();
std::vector<double> to_values(const RheologyRow& r);
RheologyRow from_values(const std::vector<double>& v);
/// Throws std::invalid_argument naming a cell that is not a number (or a wrong cell count).
RheologyRow from_cells(const std::vector<std::string>& cells);
/// Every row of a resumed rheology table (io::AtomicCsvTable::resume of rheology.csv) as
/// numbers; throws jamflow::InputError naming the table's file and the row of a bad cell.
std::vector<RheologyRow> rheology_rows(const io::AtomicCsvTable& table);

struct Estimate {
  double mean = 0.0, stderr = 0.0;
};

struct SteadyState {
  Estimate rate, eta_r, N1, N2, pressure;
  Estimate eta_hydrodynamic, eta_contact, eta_repulsion, eta_attraction;
  Estimate contacts_per_particle, frictional_fraction, max_overlap;
  int rows_used = 0, blocks = 0;
  double strain_from = 0.0, strain_to = 0.0;
  /// The error of eta_r from the autocorrelation of the rows' time per strain (independent
  /// of the blocks), and the strain between effectively independent rows, 2 tau_int x the
  /// row spacing (docs/flow-states.md, "Correlated errors").
  double eta_r_stderr_correlated = 0.0;
  double decorrelation_strain = 0.0;
};

/// Average rows after the first `transient` fraction of the strain range, with `blocks`
/// blocks (fewer if there are not 2 rows per block). Per block the rate is the time
/// average Delta strain / Delta time, and each viscosity is the block's mean stress over
/// that rate, so that eta_r = sigma/<rate> in stress control.
SteadyState steady_state(const std::vector<RheologyRow>& rows, double transient, int blocks);

/// The target-error stop (docs/flow-states.md, "Stopping at a target error").
struct TargetError {
  double relative_error = 0.0;  ///< stderr/mean of eta_r to reach; <= 0: never reached
  double min_strain = 0.0;      ///< strain of the rows (from the first) before the stop may act
  double transient = 0.2;       ///< as in steady_state
  int blocks = 10;
};

/// Whether the steady state of `rows` (the same average summary.json reports) has a relative
/// eta_r error at most the target: only after min_strain, only with every block filled
/// (an error bar from fewer blocks than asked is itself too uncertain to stop on), and with
/// the larger of the block error and the correlated error (blocks shorter than the
/// decorrelation strain underestimate the error).
bool target_error_reached(const std::vector<RheologyRow>& rows, const TargetError& target);

}  // namespace jamflow::simulation
