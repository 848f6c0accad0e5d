#pragma once
// The interaction model the solver benchmarks assemble R_FU with (bench_resistance,
// jamflow_partition_study): tangential lubrication (delta 1e-3, cut-off 0.5; method section
// 2.1), repulsion with the default Debye length, no attraction, Stokes drag `drag`.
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

}  // namespace jamflow::bench
