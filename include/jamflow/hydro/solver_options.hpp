#pragma once
// The mobility solver's settings: the one set of solver defaults of jamflow (docs/solver.md,
// "Defaults"). The scene's [solver] keys map onto this struct (simulation/solver_options.hpp),
// and every other place that states a default cites docs/solver.md.
#include <string>

namespace jamflow::hydro {

/// The preconditioner configured before PETSc's options database is read (-pc_type wins).
enum class PreconditionerKind {
  point_block_jacobi,  ///< inverse of each particle's 6 x 6 diagonal block
  block_icc,           ///< block Jacobi over the ranks, ICC(0) per block; ASM with overlap blocks
};

const char* to_string(PreconditionerKind kind);

struct SolverOptions {
  double rtol = 1e-4;          ///< CG stops at this unpreconditioned residual relative to ||b||
  int max_iterations = 10000;  ///< a solve that needs more fails (SolverError)
  int guess_depth = 3;         ///< recent solutions per slot in the initial-guess projection
  int pc_lag = 2;              ///< predictor assemblies served by one preconditioner setup
  PreconditionerKind preconditioner = PreconditionerKind::point_block_jacobi;
  /// a; width of the layer of neighbouring ghosts each rank adds to its preconditioner block
  /// (additive Schwarz, block_icc only; docs/solver.md, "Overlap"); 0: block Jacobi. Read by
  /// dynamics, which turns it into overlap blocks.
  double overlap_width = 0.0;

  /// Throws std::invalid_argument (one line naming the field) when a value is out of range.
  void validate() const;
};

}  // namespace jamflow::hydro
