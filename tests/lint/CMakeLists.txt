# Habits that keep the code layered (issue 16, item 6). Python only, no build; labels lint and
# unit, so CI (`ctest -LE long`) runs them and `ctest -L lint` runs them alone.
# lint_layering: every #include "jamflow/<m>/..." of the modules, tests and benchmarks is of a
# module the code may use, the module graph is acyclic and follows JAMFLOW_MODULES, and
# docs/architecture.md's module table names the declared dependencies (tools/check_layering.py).
add_test(NAME lint_layering COMMAND ${JAMFLOW_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_layering.py
         --root ${PROJECT_SOURCE_DIR})
set_tests_properties(lint_layering PROPERTIES TIMEOUT 60 LABELS "lint;unit")
# The checker itself, on a synthetic repository with one broken rule at a time.
add_test(NAME lint_layering_selftest
         COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_layering.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/selftest)
set_tests_properties(lint_layering_selftest PROPERTIES TIMEOUT 60 LABELS "lint;unit")
# lint_format: every C++ source formatted as .clang-format says (tools/check_format.py); only
# where clang-format is installed (tools/install-deps.sh installs Debian 12's).
find_program(JAMFLOW_CLANG_FORMAT NAMES clang-format clang-format-14)
if(JAMFLOW_CLANG_FORMAT)
  add_test(NAME lint_format COMMAND ${JAMFLOW_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_format.py
           --root ${PROJECT_SOURCE_DIR} --clang-format ${JAMFLOW_CLANG_FORMAT})
  # clang-format over every source takes 20 s on a quiet core and over 100 s on a loaded one.
  set_tests_properties(lint_format PROPERTIES TIMEOUT 300 LABELS "lint;unit")
endif()
