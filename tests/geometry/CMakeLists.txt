jamflow_add_gtest(NAME test_geometry SOURCES test_lees_edwards.cpp LIBS jamflow::geometry)
