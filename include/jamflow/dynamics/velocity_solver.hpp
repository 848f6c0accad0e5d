#pragma once
// Velocities of an inertialess configuration (docs/method.md sections 5-6): assemble R_FU, solve
// R_FU u = F for the force terms, and choose the shear rate so that sigma_xy equals the
// imposed stress (stress control) or use the imposed rate (rate control).
//
// Velocities are split by how they scale with the rate: u = u_indep + rate * u_flow,
// u_flow from the flow-driven terms at unit rate, u_indep from springs and conservative
// forces. Stress control needs both (two warm-started solves of one matrix); rate
// control between outputs needs one solve of the summed right-hand side. A full stress
// breakdown (outputs) also splits u_indep by force kind, one solve per kind present.
#include <mpi.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "jamflow/dynamics/domain.hpp"
#include "jamflow/hydro/assembly.hpp"
#include "jamflow/hydro/block_matrix.hpp"
#include "jamflow/hydro/mobility_solver.hpp"
#include "jamflow/hydro/solver_options.hpp"
#include "jamflow/pairs/pair_state.hpp"
#include "jamflow/parallel/failure_agreement.hpp"
#include "jamflow/stress/stress.hpp"

namespace jamflow::dynamics {

/// Thrown when a run cannot continue (NaN, overlap blow-up, a non-dissipative resistance).
/// Thrown collectively: every rank decides on global (reduced) data and throws together, so a
/// run can stop cleanly; anything else thrown on one rank aborts all ranks (simulation/run.cpp).
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Control { stress, rate };

/// What drives the flow: the imposed sigma_xy (in sigma0) or the imposed rate.
struct ShearDrive {
  Control control = Control::stress;
  double target = 1.0;
};

/// Velocities of every local particle (owned and ghosts), non-affine.
struct Motion {
  double rate = 0.0;
  std::vector<Vec3> u, w;
  int cg_iterations = 0;
  double seconds_assembly = 0.0, seconds_solve = 0.0, seconds_stress = 0.0;
  /// Part of seconds_assembly without communication (matrix blocks and forces): what the
  /// time balancer compares between ranks.
  double seconds_local = 0.0;
  /// sigma_xy (in sigma0) that the velocities produce; in stress control it equals the
  /// target to solver tolerance. NaN in rate control without a breakdown.
  double shear_stress = 0.0;
};

class VelocitySolver {
 public:
  /// PETSc options with `prefix` pass through (e.g. -jamflow_pc_type gamg); `options`: the
  /// mobility solve's (docs/solver.md, "Defaults").
  VelocitySolver(MPI_Comm comm, const std::string& petsc_prefix, const hydro::SolverOptions& options);

  /// Declare the matrix structure for the current pair list (call after every rebuild).
  /// `renumbered`: the particles' block numbering changed (a rebuild), so earlier solutions
  /// are no guesses any more; false for a new structure over the same numbering.
  void set_structure(const Domain& domain, const ParticleStore& store, const std::vector<char>& in_matrix,
                     bool renumbered = true);

  /// Solve at the current configuration. `breakdown`, if given, receives the stress split
  /// by its producers (costs one extra solve per force kind).
  Motion solve(const Domain& domain, const ParticleStore& store, const std::vector<pairs::PairState>& pairs,
               const pairs::ContactBook& contacts, const pairs::InteractionModel& model, const ShearDrive& drive,
               double volume, stress::StressBreakdown* breakdown = nullptr);

  /// The mobility solve (preconditioner reuse between the stages of a step, fallback count).
  hydro::MobilitySolver& mobility() { return mobility_; }
  /// The ranks agree on failure after the local part of the assembly (none: no agreement).
  void set_failure_agreement(parallel::FailureAgreement* a) { agreement_ = a; }

 private:
  MPI_Comm comm_;
  parallel::FailureAgreement* agreement_ = nullptr;
  hydro::BlockMatrix matrix_;
  hydro::MobilitySolver mobility_;
  hydro::ResistanceAssembler assembler_;
};

}  // namespace jamflow::dynamics
