#pragma once
// This process's rank in MPI_COMM_WORLD and the world's size, for tests that run under
// mpiexec (the `RANKS` registrations of jamflow_add_gtest, tests/CMakeLists.txt) or as an MPI
// singleton (rank 0 of 1).
#include <mpi.h>

namespace jamflow::testing_support {

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

inline int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

}  // namespace jamflow::testing_support
