# Every test_*.cpp of this folder is part of the kernel tests: a new kernel's test needs no edit
# here (docs/interactions.md, "Adding an interaction").
file(GLOB interaction_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
jamflow_add_gtest(NAME test_interactions SOURCES ${interaction_tests} LIBS jamflow::interactions)
