jamflow_add_gtest(NAME test_neighbour_parallel SOURCES test_neighbour_parallel.cpp
                  LIBS jamflow::neighbour jamflow::parallel RANKS 1 2 3 TIMEOUT 600)
jamflow_add_gtest(NAME test_halo SOURCES test_halo.cpp
                  LIBS jamflow::neighbour jamflow::parallel RANKS 1 2 3 8)
jamflow_add_gtest(NAME test_balance SOURCES test_balance.cpp LIBS jamflow::parallel RANKS 1 2 3)
jamflow_add_gtest(NAME test_failure_agreement SOURCES test_failure_agreement.cpp LIBS jamflow::parallel RANKS 1 2 3)
