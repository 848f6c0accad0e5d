jamflow_add_module(NAME geometry SOURCES lees_edwards.cpp)
