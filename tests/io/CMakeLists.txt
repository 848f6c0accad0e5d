jamflow_add_gtest(NAME test_io SOURCES test_io.cpp LIBS jamflow::io RANKS 1 2 3 TIMEOUT 120)
# The XDMF test also checks the sidecar with Python's XML parser and h5py (Debian python3).
if(JAMFLOW_PYTHON)
  target_compile_definitions(test_io PRIVATE JAMFLOW_PYTHON="${JAMFLOW_PYTHON}")
endif()
