jamflow_add_gtest(NAME test_simulation SOURCES test_simulation.cpp LIBS jamflow::simulation RANKS 1 2 3)
