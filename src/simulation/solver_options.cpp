// Scene [solver] -> hydro::SolverOptions (docs/solver.md, "Defaults").
#include "jamflow/simulation/solver_options.hpp"

namespace jamflow::simulation {

hydro::SolverOptions solver_options(const config::Scene::Solver& solver) {
  hydro::SolverOptions o;
  o.rtol = solver.ksp_rtol;
  o.max_iterations = solver.ksp_max_it;
  o.guess_depth = solver.guess_depth;
  o.pc_lag = solver.pc_lag;
  o.overlap_width = solver.overlap;
  o.preconditioner = solver.preconditioner == config::Preconditioner::pbjacobi
                         ? hydro::PreconditionerKind::point_block_jacobi
                         : hydro::PreconditionerKind::block_icc;
  o.validate();
  return o;
}

}  // namespace jamflow::simulation
