jamflow_add_module(NAME hydro SOURCES resistance_system.cpp assembly.cpp DEPS jamflow::pairs PkgConfig::PETSC MPI::MPI_CXX)
