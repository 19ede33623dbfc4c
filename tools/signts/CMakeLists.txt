# SPDX-License-Identifier: MIT
# Two executables (docs/design/decisions/0007-render-executable.md):
#   signts         every command but render; links no OpenGL or FFmpeg, so it starts fast
#   signts-render  the renderer (OSMesa, libavcodec); `signts render` and
#                  `signts demux --render` run it from beside the signts binary
add_library(signts_commands STATIC
  codec_options.cpp
  info_describe.cpp
  sibling.cpp
  cmd_generate.cpp
  cmd_encode.cpp
  cmd_decode.cpp
  cmd_eval.cpp
  cmd_info.cpp
  cmd_mux.cpp
  cmd_demux.cpp
  cmd_bitrate.cpp
  cmd_export.cpp
  cmd_import.cpp
  cmd_train.cpp
  # more command files are listed below by their owners (keep one line each)
  live_common.cpp cmd_send.cpp cmd_receive.cpp
  ts_io_options.cpp cmd_relay.cpp mux_live_cli.cpp
  chart_loader.cpp
)
# The chart writer of `bitrate --plot` is a plugin loaded on first use, so
# that signts links no cairo (and none of the X11, fontconfig and freetype
# libraries behind it): 26 shared libraries at start-up become 6.
include(GNUInstallDirs)
file(RELATIVE_PATH _chart_rel ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/signts)
target_compile_definitions(signts_commands PRIVATE SIGNTS_CHART_PLUGIN_REL="${_chart_rel}")
add_library(signts-chart MODULE chart_plugin.cpp)
target_include_directories(signts-chart PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(signts-chart PRIVATE signts::report $<BUILD_INTERFACE:signts_warnings>)
set_target_properties(signts-chart PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
                      CXX_VISIBILITY_PRESET hidden)
foreach(lib signts_core signts_ts signts_report)  # static libraries inside a shared object
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
target_include_directories(signts_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(signts_commands PUBLIC signts::codec signts::ts signts::report signts::import signts::live
  signts_tools_common
  PRIVATE $<BUILD_INTERFACE:signts_warnings>)

add_executable(signts main.cpp)
target_link_libraries(signts PRIVATE signts_commands $<BUILD_INTERFACE:signts_warnings>)
target_link_options(signts PRIVATE -Wl,--as-needed)  # no NEEDED libcairo: nothing in signts calls it
add_dependencies(signts signts-chart)

add_executable(signts-render render_main.cpp cmd_render.cpp)
target_link_libraries(signts-render PRIVATE signts_commands signts::render $<BUILD_INTERFACE:signts_warnings>)
# Building signts builds its sibling too, so `signts render` always finds it.
add_dependencies(signts signts-render)

# signts-view: the viewer window (GLFW + libGL, never OSMesa: both export gl*).
find_package(glfw3 QUIET)
find_package(OpenGL QUIET)
if(glfw3_FOUND AND OPENGL_FOUND)
  add_executable(signts-view view_main.cpp cmd_view.cpp view_window.cpp)
  target_link_libraries(signts-view PRIVATE signts_commands signts_render_gl glfw OpenGL::GL
                        $<BUILD_INTERFACE:signts_warnings>)
  add_dependencies(signts signts-view)
else()
  message(STATUS "signts view: GLFW or OpenGL not found, the viewer is not built (scripts/install-deps.sh)")
endif()

install(TARGETS signts signts-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS signts-chart LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/signts)
if(TARGET signts-view)
  install(TARGETS signts-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# signts(1), generated from the --help texts with help2man (when installed).
find_program(SIGNTS_HELP2MAN help2man)
if(SIGNTS_HELP2MAN)
  set(_man ${CMAKE_CURRENT_BINARY_DIR}/signts.1)
  add_custom_command(OUTPUT ${_man}
    COMMAND ${CMAKE_COMMAND} -DSIGNTS_BIN=$<TARGET_FILE:signts> -DHELP2MAN=${SIGNTS_HELP2MAN}
            -DOUT=${_man} -P ${PROJECT_SOURCE_DIR}/cmake/signts_manpage.cmake
    DEPENDS signts signts-render ${PROJECT_SOURCE_DIR}/cmake/signts_manpage.cmake
    COMMENT "signts.1 (help2man)" VERBATIM)
  add_custom_target(signts_manpage ALL DEPENDS ${_man})
  install(FILES ${_man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
