jamflow_add_module(NAME parallel SOURCES exchange.cpp decomposition.cpp migration.cpp halo.cpp balance.cpp failure_agreement.cpp
                   DEPS jamflow::particles MPI::MPI_CXX METIS::METIS)
