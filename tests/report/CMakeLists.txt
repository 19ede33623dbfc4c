# SPDX-License-Identifier: MIT
if(NOT TARGET signts_report)
  return()
endif()
signts_add_test_binary(signts_report_tests chart_test.cpp)
target_link_libraries(signts_report_tests PRIVATE signts::report)

# A program on signts::ts alone: its ELF must not need libpng or cairo.
add_executable(signts_ts_only_probe ts_only_probe.cpp)
target_link_libraries(signts_ts_only_probe PRIVATE signts::ts $<BUILD_INTERFACE:signts_warnings>)
find_program(SIGNTS_READELF readelf)
find_program(SIGNTS_LDD ldd)
add_test(NAME report.ts_only_links_no_png_or_cairo
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:signts_ts_only_probe> -DREADELF=${SIGNTS_READELF}
          -DLDD=${SIGNTS_LDD} -DSAMPLE=${PROJECT_SOURCE_DIR}/samples/broadcast_cbr.ts
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_needed.cmake)

# The signts binary itself draws charts through the libsignts-chart.so plugin
# (tools/signts/chart_loader.cpp): it must not need cairo at start-up either.
if(TARGET signts)
  add_test(NAME report.signts_binary_links_no_png_or_cairo
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:signts> -DREADELF=${SIGNTS_READELF}
            -DLDD=${SIGNTS_LDD} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_needed.cmake)
endif()

# The chart of a real analysed TS (the bundled broadcast sample after a mux),
# checked as a file: PNG signature and IHDR size, SVG parsed as XML.
if(TARGET signts AND EXISTS ${SIGNTS_PYTHON})
  foreach(fmt png svg)
    add_test(NAME report.bitrate_chart_${fmt}
      COMMAND ${SIGNTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_chart.py $<TARGET_FILE:signts>
              ${PROJECT_SOURCE_DIR}/samples ${fmt})
    set_tests_properties(report.bitrate_chart_${fmt} PROPERTIES TIMEOUT 120)
  endforeach()
endif()
