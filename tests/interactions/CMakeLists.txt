jamflow_add_gtest(NAME test_interactions
                  SOURCES test_lubrication.cpp test_contact.cpp test_conservative.cpp
                  LIBS jamflow::interactions)
