jamflow_add_module(NAME io
  SOURCES atomic_file.cpp h5_file.cpp snapshot.cpp
  DEPS jamflow::particles HDF5::HDF5 MPI::MPI_CXX)
