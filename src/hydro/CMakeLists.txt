jamflow_add_module(NAME hydro SOURCES solver_options.cpp preconditioner_policy.cpp block_matrix.cpp mobility_solver.cpp
                   solve_diagnostics.cpp matrix_diagnostics.cpp solution_history.cpp assembly.cpp petsc_errors.cpp
                   DEPS jamflow::pairs PkgConfig::PETSC MPI::MPI_CXX)
