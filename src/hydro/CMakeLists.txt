jamflow_add_module(NAME hydro SOURCES resistance_system.cpp DEPS PkgConfig::PETSC MPI::MPI_CXX)
