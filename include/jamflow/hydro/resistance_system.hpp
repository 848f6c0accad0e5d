#pragma once
// A BlockMatrix and the MobilitySolver on it, as one object: the convenience of tests,
// benchmarks and one-off assemblies (hydro::assemble_resistance). The engine
// (dynamics::VelocitySolver) holds the two parts itself. Every call forwards to a part;
// see block_matrix.hpp, mobility_solver.hpp and matrix_diagnostics.hpp for what it does.
#include <string>
#include <utility>
#include <vector>

#include "jamflow/hydro/block_matrix.hpp"
#include "jamflow/hydro/matrix_diagnostics.hpp"
#include "jamflow/hydro/mobility_solver.hpp"
#include "jamflow/hydro/solver_options.hpp"

namespace jamflow::hydro {

class ResistanceSystem {
 public:
  /// `options_prefix` for the options database (e.g. "jamflow_" -> -jamflow_ksp_type).
  explicit ResistanceSystem(MPI_Comm comm, const std::string& options_prefix = "",
                            const SolverOptions& options = SolverOptions{})
      : matrix_(comm, options_prefix), solver_(matrix_, options) {}

  /// BlockMatrix::set_structure, then MobilitySolver::set_structure; true when the Mat was rebuilt.
  bool set_structure(PetscInt n_local_blocks, PetscInt first_global_block,
                     const std::vector<std::vector<PetscInt>>& columns_per_local_row,
                     const std::vector<PetscInt>& overlap_blocks = {}) {
    const StructureChange change = matrix_.set_structure(n_local_blocks, first_global_block, columns_per_local_row);
    solver_.set_structure(change, overlap_blocks);
    return change.rebuilt;
  }
  void begin_assembly() { matrix_.begin_assembly(); }
  void add_block(PetscInt row, PetscInt col, const Block6& block) { matrix_.add_block(row, col, block); }
  void end_assembly() {
    matrix_.end_assembly();
    solver_.matrix_assembled();
  }
  void assemble_all(const std::vector<double>& values) {
    matrix_.assemble_all(values);
    solver_.matrix_assembled();
  }
  SolveStats solve(const double* rhs_local, double* x_local, int slot) {
    return solver_.solve(rhs_local, x_local, slot);
  }
  std::vector<SolveStats> solve_many(const std::vector<const double*>& rhs_local, const std::vector<double*>& x_local,
                                     const std::vector<int>& slots,
                                     MultiRhsMethod method = MultiRhsMethod::kSequentialSolves) {
    return solver_.solve_many(rhs_local, x_local, slots, method);
  }
  void multiply(const double* x_local, double* y_local) const { matrix_.multiply(x_local, y_local); }

  BlockMatrix& blocks() { return matrix_; }
  const BlockMatrix& blocks() const { return matrix_; }
  MobilitySolver& solver() { return solver_; }
  const MobilitySolver& solver() const { return solver_; }
  Mat matrix() const { return matrix_.handle(); }
  KSP ksp() const { return solver_.ksp(); }
  PetscInt local_size() const { return matrix_.local_size(); }
  PetscInt first_block() const { return matrix_.first_block(); }

 private:
  BlockMatrix matrix_;
  MobilitySolver solver_;
};

}  // namespace jamflow::hydro
