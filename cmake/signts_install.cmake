# SPDX-License-Identifier: MIT
# Install rules and the CMake package (find_package(signts CONFIG)).
#
# A library joins the package with one line in its CMakeLists.txt, after
# add_library():
#   signts_install_library(signts_live live)     # -> signts::live
# It installs the library and its include/ tree and exports the target under
# the signts:: namespace. Its external dependencies must be found again by
# cmake/signtsConfig.cmake.in (find_dependency / pkg_check_modules): add them
# there when a library brings a new one.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SIGNTS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/signts CACHE STRING
    "where signtsConfig.cmake is installed, relative to the prefix")

# signts_install_library(<target> <export name>)
function(signts_install_library target export_name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT signtsTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include/signts)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/signts
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  endif()
  set_property(GLOBAL APPEND PROPERTY SIGNTS_EXPORTED_LIBRARIES ${target})
endfunction()

# Called once at the end of the top-level CMakeLists.txt, when every library
# has registered itself.
function(signts_install_package)
  install(EXPORT signtsTargets NAMESPACE signts:: FILE signtsTargets.cmake
          DESTINATION ${SIGNTS_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/signtsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/signtsConfig.cmake INSTALL_DESTINATION ${SIGNTS_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/signtsConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/signtsConfig.cmake ${PROJECT_BINARY_DIR}/signtsConfigVersion.cmake
          DESTINATION ${SIGNTS_INSTALL_CMAKEDIR})

  # pkg-config: every library, dependents first (static archives need the order).
  get_property(libs GLOBAL PROPERTY SIGNTS_EXPORTED_LIBRARIES)
  list(REVERSE libs)
  set(SIGNTS_PC_LIBS "")
  foreach(lib IN LISTS libs)
    string(APPEND SIGNTS_PC_LIBS " -l${lib}")
  endforeach()
  # The .pc file finds the prefix from its own place (relocatable, like the CMake package).
  set(SIGNTS_PC_UP "")
  string(REPLACE "/" ";" parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
  foreach(part IN LISTS parts)
    string(APPEND SIGNTS_PC_UP "../")
  endforeach()
  string(REGEX REPLACE "/$" "" SIGNTS_PC_UP "${SIGNTS_PC_UP}")
  configure_file(${PROJECT_SOURCE_DIR}/cmake/signts.pc.in ${PROJECT_BINARY_DIR}/signts.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/signts.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

  install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/samples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/samples)
endfunction()
