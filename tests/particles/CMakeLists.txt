# Fast tests of initial configurations and the LF_DEM text format (unit label, seconds).
jamflow_add_gtest(NAME test_particles
                  SOURCES test_initial_configuration.cpp test_lfdem_format.cpp
                  LIBS jamflow::particles
                  TIMEOUT 120)
