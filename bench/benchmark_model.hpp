#pragma once
// The interaction model the solver benchmarks assemble R_FU with (bench_resistance,
// jamflow_partition_study): tangential lubrication (delta 1e-3, cut-off 0.5; method section
// 2.1), repulsion with the default Debye length, no attraction, Stokes drag `drag`; and the
// solver options both measured with.
#include "jamflow/hydro/solver_options.hpp"
#include "jamflow/pairs/interaction_model.hpp"

namespace jamflow::bench {

inline pairs::InteractionModel benchmark_model(double drag = 1.0) {
  pairs::InteractionModel m;
  m.lubrication = interactions::LubricationModel::tangential;
  m.regularisation = 1e-3;
  m.max_gap = 0.5;
  m.drag = drag;
  m.repulsion = true;
  return m;
}

/// What the benchmarks measured when they were written (block Jacobi + ICC(0), a setup at
/// every assembly, the plain warm start); -pc_type and the other options still override it.
inline hydro::SolverOptions block_icc_options(double rtol = 1e-8) {
  hydro::SolverOptions o;
  o.rtol = rtol;
  o.guess_depth = 1;
  o.pc_lag = 1;
  o.preconditioner = hydro::PreconditionerKind::block_icc;
  return o;
}

}  // namespace jamflow::bench
