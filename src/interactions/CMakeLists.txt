jamflow_add_module(NAME interactions
                   SOURCES lubrication.cpp contact.cpp conservative.cpp
                   DEPS jamflow::geometry)
