jamflow_add_module(NAME particles SOURCES configuration.cpp DEPS jamflow::geometry)
