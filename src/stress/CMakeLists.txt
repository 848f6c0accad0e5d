jamflow_add_module(NAME stress SOURCES stress.cpp DEPS jamflow::pairs MPI::MPI_CXX)
