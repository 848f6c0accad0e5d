jamflow_add_gtest(NAME test_hydro SOURCES test_hydro.cpp LIBS jamflow::hydro RANKS 1 2 3 TIMEOUT 120)

# Measurement program behind docs/solver.md and bench/results/solver_two_rhs/ (not a test).
add_executable(hydro_measure_solver measure_solver.cpp)
target_link_libraries(hydro_measure_solver PRIVATE jamflow::hydro jamflow_warnings)
target_include_directories(hydro_measure_solver PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)

jamflow_add_gtest(NAME test_solution_history SOURCES test_solution_history.cpp LIBS jamflow::hydro RANKS 1 2 TIMEOUT 120)

# PreconditionerPolicy's decisions and SolverOptions' checks (no solve).
jamflow_add_gtest(NAME test_preconditioner_policy SOURCES test_preconditioner_policy.cpp LIBS jamflow::hydro TIMEOUT 60)
