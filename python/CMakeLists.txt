# SPDX-License-Identifier: MIT
# The Python module `signts` (pybind11 + numpy, Debian's python3). Built into
# build/python: PYTHONPATH=build/python /usr/bin/python3 -c "import signts".
pybind11_add_module(signts_python MODULE signts_module.cpp)
set_target_properties(signts_python PROPERTIES OUTPUT_NAME signts
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(signts_python PRIVATE signts::codec signts::ts signts::import
                      $<BUILD_INTERFACE:signts_warnings>)
# The static libraries go into a shared object.
foreach(lib signts_core signts_codec signts_ts signts_import)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
# Installed beside the interpreter's other site packages:
# <prefix>/lib/python3/dist-packages (Debian's layout) unless told otherwise.
set(SIGNTS_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "where the Python module is installed, relative to the prefix")
install(TARGETS signts_python LIBRARY DESTINATION ${SIGNTS_PYTHON_INSTALL_DIR})
