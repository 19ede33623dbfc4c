# SPDX-License-Identifier: MIT
# install.samples_cpp: installs this build into a fresh prefix, builds
# samples/cpp against that prefix alone (find_package(signts CONFIG)) and runs
# the three programs on the bundled samples/ data; builds tests/install/consumer
# the same way (signts::ts alone links no libpng or cairo; signts::report charts).
find_program(SIGNTS_READELF readelf)
find_program(SIGNTS_LDD ldd)
add_test(NAME install.samples_cpp
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX=${CMAKE_CXX_COMPILER}
    -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DPYTHON=$<$<TARGET_EXISTS:signts_python>:${Python_EXECUTABLE}>
    -DREADELF=${SIGNTS_READELF} -DLDD=${SIGNTS_LDD}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.samples_cpp PROPERTIES TIMEOUT 300 LABELS install)
