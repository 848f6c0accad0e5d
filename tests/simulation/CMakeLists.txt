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
jamflow_add_gtest(NAME test_stiffness_adaptation SOURCES test_stiffness_adaptation.cpp LIBS jamflow::simulation RANKS 1 2 TIMEOUT 300)
jamflow_add_gtest(NAME test_solver_overlap SOURCES test_solver_overlap.cpp LIBS jamflow::simulation RANKS 1 2)
jamflow_add_gtest(NAME test_step_control SOURCES test_step_control.cpp LIBS jamflow::simulation)
jamflow_add_gtest(NAME test_checkpoint_input SOURCES test_checkpoint_input.cpp LIBS jamflow::simulation)
# A test-only force kind registered through RunOptions (docs/interactions.md, "Adding an interaction").
jamflow_add_gtest(NAME test_registered_kind SOURCES test_registered_kind.cpp LIBS jamflow::simulation RANKS 1 2)

# Any rank failed, all ranks stop (docs/testing.md, "Fault injection"): one rank fails in each
# stage (JAMFLOW_INJECT_FAULT), at 2 and 3 ranks: exit 3, one line naming rank and stage, the
# last checkpoint restarts to the uninterrupted run.
foreach(np 2 3)
  add_test(NAME fault_stages_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/fault_stages_np${np}
                   ${MPIEXEC_EXECUTABLE} ${np} stages)
  set_tests_properties(fault_stages_np${np} PROPERTIES TIMEOUT 600 PROCESSORS ${np}
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "mpi")
endforeach()
# kill -9 in mid-write (a few write calls of the second checkpoint and of a snapshot) and a full
# disk (file-size limit): the previous checkpoint is kept and the restart equals the
# uninterrupted run. The sweep over every write call is the long test fault_kill_sweep.
foreach(np 1 2)
  add_test(NAME fault_kills_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/fault_kills_np${np}
                   ${MPIEXEC_EXECUTABLE} ${np} kills --kills 1,4,9,200)
  set_tests_properties(fault_kills_np${np} PROPERTIES TIMEOUT 600 PROCESSORS ${np}
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "mpi")
  add_test(NAME fault_disk_full_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/fault_disk_full_np${np}
                   ${MPIEXEC_EXECUTABLE} ${np} disk)
  set_tests_properties(fault_disk_full_np${np} PROPERTIES TIMEOUT 300 PROCESSORS ${np}
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "mpi")
  # A real ENOSPC inside HDF5: the run's folder on a small tmpfs, filled in mid-write. Needs
  # root and unshare -m for the mount; skipped (exit 77) where the machine does not allow it.
  add_test(NAME fault_enospc_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/fault_enospc_np${np}
                   ${MPIEXEC_EXECUTABLE} ${np} enospc)
  set_tests_properties(fault_enospc_np${np} PROPERTIES TIMEOUT 300 PROCESSORS ${np} SKIP_RETURN_CODE 77
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "mpi")
  add_test(NAME fault_kill_sweep_np${np}
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py $<TARGET_FILE:jamflow>
                   ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/fault_kill_sweep_np${np}
                   ${MPIEXEC_EXECUTABLE} ${np} kills --csv ${CMAKE_CURRENT_BINARY_DIR}/kill_sweep_np${np}.csv)
  set_tests_properties(fault_kill_sweep_np${np} PROPERTIES TIMEOUT 7200 PROCESSORS ${np}
                       ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "long")
endforeach()

# Soak (issue 17 item 6): 10^5 steps at N = 500 on 2 ranks, resident memory flat, the restart
# from a late checkpoint equal to the uninterrupted run (bench/results/soak_N500_np2/).
add_test(NAME soak_N500_np2
         COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/soak.py $<TARGET_FILE:jamflow>
                 ${PROJECT_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/soak_N500_np2
                 ${MPIEXEC_EXECUTABLE} --ranks 2 --particles 500 --strain 6 --min-steps 100000
                 --csv ${CMAKE_CURRENT_BINARY_DIR}/soak_N500_np2_rss.csv)
set_tests_properties(soak_N500_np2 PROPERTIES TIMEOUT 36000 PROCESSORS 2
                     ENVIRONMENT "${JAMFLOW_MPI_TEST_ENV}" LABELS "long")
