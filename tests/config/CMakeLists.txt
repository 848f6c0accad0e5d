jamflow_add_gtest(NAME test_config SOURCES test_config.cpp LIBS jamflow::config jamflow::simulation LABELS unit)
