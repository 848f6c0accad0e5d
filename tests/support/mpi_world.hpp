#pragma once
// This process's rank in MPI_COMM_WORLD and the world's size, for tests that run under
// mpiexec (the `RANKS` registrations of jamflow_add_gtest, tests/CMakeLists.txt) or as an MPI
// singleton (rank 0 of 1), and a scratch folder shared by the world's ranks.
#include <mpi.h>

#include <filesystem>
#include <string>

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

/// `<temp>/jamflow_test_<what>_np<world size>_<name>`, removed by rank 0 (every rank returns
/// once it is gone), so that runs on other rank counts do not share it.
inline std::string fresh_world_dir(const std::string& what, const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("jamflow_test_" + what + "_np" + std::to_string(world_size()) + "_" + name))
                              .string();
  if (world_rank() == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

}  // namespace jamflow::testing_support
