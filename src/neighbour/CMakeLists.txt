jamflow_add_module(NAME neighbour SOURCES pair_list.cpp DEPS jamflow::particles MPI::MPI_CXX)
