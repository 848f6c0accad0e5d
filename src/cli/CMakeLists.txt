add_executable(jamflow main.cpp)
target_link_libraries(jamflow PRIVATE jamflow::simulation jamflow::campaign jamflow::model jamflow::interactions CLI11::CLI11
                      PkgConfig::PETSC MPI::MPI_CXX)
target_compile_definitions(jamflow PRIVATE JAMFLOW_VERSION="${PROJECT_VERSION}-${JAMFLOW_GIT_VERSION}")
target_compile_options(jamflow PRIVATE -Wall -Wextra)
