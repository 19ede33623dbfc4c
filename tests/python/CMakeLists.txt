# SPDX-License-Identifier: MIT
# python.pytest: the pytest suite of the module in build/python, run with the
# interpreter it was built for.
add_test(NAME python.pytest
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES TIMEOUT 300 LABELS python
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SIGNTS_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;SIGNTS_BIN=$<$<TARGET_EXISTS:signts>:$<TARGET_FILE:signts>>")
