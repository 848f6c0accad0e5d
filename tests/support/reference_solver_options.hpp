#pragma once
// Solver options for tests that check the solve itself (against dense references, or PETSc
// behaviour) rather than the engine: tight tolerance, block Jacobi + ICC(0), a setup at every
// assembly, the plain warm start. These were ResistanceSystem's own defaults before the one
// set of defaults moved to hydro::SolverOptions (docs/solver.md, "Defaults"), so these tests
// keep what they were written against.
#include "jamflow/hydro/solver_options.hpp"

namespace jamflow::testing_support {

inline hydro::SolverOptions reference_solver_options(double rtol = 1e-8) {
  hydro::SolverOptions o;
  o.rtol = rtol;
  o.max_iterations = 10000;
  o.guess_depth = 1;
  o.pc_lag = 1;
  o.preconditioner = hydro::PreconditionerKind::block_icc;
  return o;
}

}  // namespace jamflow::testing_support
