# SPDX-License-Identifier: MIT
include(GoogleTest)
# Test data in ../shared (real captures) is found through this definition;
# tests that need it skip with a message when it is absent.
get_filename_component(SIGNTS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(SIGNTS_TEST_DEFS
  SIGNTS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SIGNTS_SHARED_DIR="${SIGNTS_SHARED_DIR}"
  SIGNTS_BIN="$<TARGET_FILE:signts>")

function(signts_add_test_binary name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main $<BUILD_INTERFACE:signts_warnings>)
  target_compile_definitions(${name} PRIVATE ${SIGNTS_TEST_DEFS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  # PRE_TEST: the list is made when ctest runs, with its environment, so that
  # SIGNTS_SHARED_DIR (tests/support/test_data.hpp) decides which data tests exist.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# SIGNTS_SKIP_TEST_AREAS: a developer's escape hatch to build without some
# areas' tests (e.g. while they are being rewritten). CI leaves it empty.
set(SIGNTS_SKIP_TEST_AREAS "" CACHE STRING "test areas not to build")
foreach(area core codec ts report import render tools live fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt AND NOT area IN_LIST SIGNTS_SKIP_TEST_AREAS
     AND NOT area IN_LIST SIGNTS_SKIP_AREAS)
    add_subdirectory(${area})
  endif()
endforeach()
# The install test: the package as users get it (tests/install/). Not in
# sanitizer builds, whose libraries need the sanitizer runtime in every consumer.
if(NOT SIGNTS_SANITIZE)
  add_subdirectory(install)
endif()
# The Python module's pytest suite, with Debian's interpreter (tests/python/).
if(TARGET signts_python)
  add_subdirectory(python)
endif()
