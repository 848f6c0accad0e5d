# ---- decomposition-quality predictor (helper "predict"): partition_columns without ranks ----
add_library(bench_decomposition_predictor STATIC decomposition_predictor.cpp)
target_include_directories(bench_decomposition_predictor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_decomposition_predictor PUBLIC jamflow::parallel)
target_compile_options(bench_decomposition_predictor PRIVATE -Wall -Wextra -Wpedantic)
add_executable(jamflow_predict_decomposition predict_decomposition.cpp)
target_link_libraries(jamflow_predict_decomposition PRIVATE bench_decomposition_predictor jamflow::particles
                      CLI11::CLI11 fmt::fmt)
target_compile_options(jamflow_predict_decomposition PRIVATE -Wall -Wextra -Wpedantic)
if(JAMFLOW_BUILD_TESTS)
  # parts_near vs ColumnDecomposition::ranks_near needs a 4-rank communicator. The MPI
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
           COMMAND bash -c "'${CMAKE_CURRENT_SOURCE_DIR}/strong_scaling.sh' -j '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_jamflow.sh' -m '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_mpiexec.sh' -n 20,40 -r 1,2 -o '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke.csv' -w '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke' -x shear.strain=0.01 && '${CMAKE_CURRENT_SOURCE_DIR}/weak_scaling.sh' -j '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_jamflow.sh' -m '${CMAKE_CURRENT_SOURCE_DIR}/testdata/fake_mpiexec.sh' -p 10 -r 1,2 -o '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke.csv' -w '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke' && test $(wc -l < '${CMAKE_CURRENT_BINARY_DIR}/strong_smoke.csv') -eq 5 && test $(wc -l < '${CMAKE_CURRENT_BINARY_DIR}/weak_smoke.csv') -eq 3")
  set_tests_properties(scaling_scripts_smoke PROPERTIES LABELS unit TIMEOUT 30)
  add_test(NAME collect_scaling_selftest COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/collect_scaling.py --self-test)
  set_tests_properties(collect_scaling_selftest PROPERTIES LABELS unit TIMEOUT 30)
endif()
