# Benchmarks: executables only. Long runs are started by the scripts next to them
# (run_resistance_bench.sh); ctest only runs a tiny smoke run of each program (label unit,
# a few seconds) so that the benchmark code keeps compiling and running.

# The Domain lives in the dynamics module; until src/dynamics/CMakeLists.txt exists its one
# source is compiled here.
if(TARGET jamflow::dynamics)
  set(bench_domain_lib jamflow::dynamics)
else()
  add_library(bench_domain STATIC ${PROJECT_SOURCE_DIR}/src/dynamics/domain.cpp)
  target_include_directories(bench_domain PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(bench_domain PUBLIC jamflow::pairs jamflow::parallel jamflow::neighbour MPI::MPI_CXX
                        PRIVATE jamflow_warnings)
  set(bench_domain_lib bench_domain)
endif()

add_executable(bench_resistance bench_resistance.cpp)
target_link_libraries(bench_resistance PRIVATE jamflow::hydro jamflow::pairs jamflow::particles
                      ${bench_domain_lib} CLI11::CLI11 PkgConfig::PETSC MPI::MPI_CXX)
target_link_libraries(bench_resistance PRIVATE jamflow_warnings)

if(JAMFLOW_BUILD_TESTS)
  set(bench_env
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1;OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1")
  add_test(NAME bench_resistance_smoke COMMAND bench_resistance --smoke)
  set_tests_properties(bench_resistance_smoke PROPERTIES LABELS unit TIMEOUT 60 ENVIRONMENT "${bench_env}")
  add_test(NAME bench_resistance_smoke_np2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS}
                   $<TARGET_FILE:bench_resistance> ${MPIEXEC_POSTFLAGS} --smoke)
  set_tests_properties(bench_resistance_smoke_np2 PROPERTIES LABELS "unit;mpi" PROCESSORS 2 TIMEOUT 60
                       ENVIRONMENT "${bench_env}")
endif()

# ---- decomposition-quality predictor (helper "predict"): partition_columns without ranks ----
add_library(bench_decomposition_predictor STATIC decomposition_predictor.cpp)
target_include_directories(bench_decomposition_predictor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_decomposition_predictor PUBLIC jamflow::parallel)
target_link_libraries(bench_decomposition_predictor PRIVATE jamflow_warnings)
add_executable(jamflow_predict_decomposition predict_decomposition.cpp)
target_link_libraries(jamflow_predict_decomposition PRIVATE bench_decomposition_predictor jamflow::particles
                      CLI11::CLI11 fmt::fmt)
target_link_libraries(jamflow_predict_decomposition PRIVATE jamflow_warnings)
if(JAMFLOW_BUILD_TESTS)
  # owners_near vs ColumnDecomposition::ranks_near needs a 4-rank communicator. The MPI
  # environment variable of tests/CMakeLists.txt is scoped to that directory: repeat it.
  set(JAMFLOW_MPI_TEST_ENV
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1;OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1")
  jamflow_add_gtest(NAME test_decomposition_predictor SOURCES test_decomposition_predictor.cpp
                    LIBS bench_decomposition_predictor RANKS 4 TIMEOUT 60)
  add_test(NAME predict_decomposition_smoke
           COMMAND jamflow_predict_decomposition --n 2000 --p-max 16
                   --csv ${CMAKE_CURRENT_BINARY_DIR}/decomposition_smoke.csv
                   --md ${CMAKE_CURRENT_BINARY_DIR}/decomposition_smoke.md)
  set_tests_properties(predict_decomposition_smoke PROPERTIES LABELS unit TIMEOUT 10
                       FIXTURES_SETUP decomposition_smoke_csv)
  add_test(NAME plot_decomposition_smoke
           COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot_decomposition.py
                   ${CMAKE_CURRENT_BINARY_DIR}/decomposition_smoke.csv ${CMAKE_CURRENT_BINARY_DIR}/decomposition_smoke.png)
  set_tests_properties(plot_decomposition_smoke PROPERTIES LABELS unit TIMEOUT 30
                       FIXTURES_REQUIRED decomposition_smoke_csv)
  # Scaling scripts end to end with a stand-in jamflow and launcher (testdata/), and the collector.
  add_test(NAME scaling_scripts_smoke
           COMMAND bash -c "'${CMAKE_CURRENT_SOURCE_DIR}/scaling.sh' strong -j '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_jamflow.sh' -m '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_mpiexec.sh' -n 20,40 -r 1,2 -o '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke.csv' -w '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke' -x shear.strain=0.01 && '${CMAKE_CURRENT_SOURCE_DIR}/scaling.sh' weak -j '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_jamflow.sh' -m '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_mpiexec.sh' -p 10 -r 1,2 -o '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke.csv' -w '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke' && test $(wc -l < '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke.csv') -eq 5 && test $(wc -l < '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke.csv') -eq 3")
  set_tests_properties(scaling_scripts_smoke PROPERTIES LABELS unit TIMEOUT 30)
  add_test(NAME collect_scaling_selftest COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/collect_scaling.py --self-test)
  set_tests_properties(collect_scaling_selftest PROPERTIES LABELS unit TIMEOUT 30)
  # The speed-against-error comparison: LF_DEM axes and Lees-Edwards images.
  add_test(NAME engine_bench_selftest COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/engine_bench.py --self-test)
  set_tests_properties(engine_bench_selftest PROPERTIES LABELS unit TIMEOUT 30)
  # The decorrelation-strain estimator against AR(1) series with exact tau_int.
  add_test(NAME decorrelation_selftest COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/decorrelation.py --self-test)
  set_tests_properties(decorrelation_selftest PROPERTIES LABELS unit TIMEOUT 60)
endif()

# ---- solver-partition study (issue 4): CG iterations of 2-block Jacobi for several partitions ----
add_executable(jamflow_partition_study partition_study.cpp)
target_link_libraries(jamflow_partition_study PRIVATE jamflow::hydro jamflow::pairs jamflow::particles
                      jamflow::parallel ${bench_domain_lib} CLI11::CLI11 METIS::METIS PkgConfig::PETSC MPI::MPI_CXX)
target_link_libraries(jamflow_partition_study PRIVATE jamflow_warnings)
if(JAMFLOW_BUILD_TESTS)
  # Smoke run on the committed N = 500 sheared state: the program must assemble, partition and
  # print its table (the one-block reference row); the study itself is run by hand (bench/results/partition_study/).
  add_test(NAME partition_study_smoke
           COMMAND jamflow_partition_study --config ${PROJECT_SOURCE_DIR}/bench/testdata/states/N500_s1/final_configuration.dat)
  set_tests_properties(partition_study_smoke PROPERTIES LABELS unit TIMEOUT 120 ENVIRONMENT "${bench_env}"
                       PASS_REGULAR_EXPRESSION "\\| one-block \\| 500 / 0 \\|")
endif()

# ---- flow-state verdicts replayed on recorded step histories (issue 14, bench/results/verdict_cost/) ----
add_executable(jamflow_replay_verdict replay_verdict.cpp)
target_link_libraries(jamflow_replay_verdict PRIVATE jamflow::simulation CLI11::CLI11 fmt::fmt)
target_link_libraries(jamflow_replay_verdict PRIVATE jamflow_warnings)
