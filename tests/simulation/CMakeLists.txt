# 14 end-to-end runs per rank count (about 85 s at 2 ranks on a quiet 2-core machine): twice the
# default timeout, so that a loaded CI machine does not cut it short.
jamflow_add_gtest(NAME test_simulation SOURCES test_simulation.cpp LIBS jamflow::simulation RANKS 1 2 3 TIMEOUT 600)

# Kill -9 in the middle of a run, restart, compare (bitwise on 1 rank, tolerance on 2).
foreach(np 1 2)
  add_test(NAME kill_restart_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/kill_restart.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${np} ${CMAKE_CURRENT_BINARY_DIR}/kill_restart_np${np}
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(kill_restart_np${np} PROPERTIES TIMEOUT 300 PROCESSORS ${np}
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "mpi")
endforeach()

jamflow_add_gtest(NAME test_solver_fallback SOURCES test_solver_fallback.cpp LIBS jamflow::simulation)
jamflow_add_gtest(NAME test_flow_state_statistics SOURCES test_flow_state_statistics.cpp LIBS jamflow::simulation)
jamflow_add_gtest(NAME test_autocorrelation SOURCES test_autocorrelation.cpp LIBS jamflow::simulation)
jamflow_add_gtest(NAME test_solver_overlap SOURCES test_solver_overlap.cpp LIBS jamflow::simulation RANKS 1 2)
jamflow_add_gtest(NAME test_step_control SOURCES test_step_control.cpp LIBS jamflow::simulation)
jamflow_add_gtest(NAME test_checkpoint_input SOURCES test_checkpoint_input.cpp LIBS jamflow::simulation)
