# SPDX-License-Identifier: MIT
# Run by ctest (tests/install/CMakeLists.txt). Every step must succeed; the
# programs' output is checked for what the sample data must give.
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${what} failed (${rc})\n${out}\n${err}")
  endif()
  set(step_out "${out}" PARENT_SCOPE)
endfunction()
function(expect text regex)
  if(NOT "${text}" MATCHES "${regex}")
    message(FATAL_ERROR "install test: expected /${regex}/ in:\n${text}")
  endif()
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(samples_build ${WORK_DIR}/samples)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/signts bin/signts-render include/signts/ts/mux.hpp include/signts/report/bitrate_chart.hpp
          lib/cmake/signts/signtsConfig.cmake lib/pkgconfig/signts.pc share/man/man1/signts.1
          share/doc/signts/README.md)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install test: ${f} is not installed")
  endif()
endforeach()
# No private header and no libdvbpsi type in what is installed.
file(GLOB_RECURSE headers ${prefix}/include/*.hpp)
foreach(h IN LISTS headers)
  file(READ ${h} text)
  if(text MATCHES "<dvbpsi/|dvbpsi_[a-z_]+_t[^a-z_]|#include \"[^s]|#include \"s[^i]|#include \"signts/[a-z]+/src/")
    message(FATAL_ERROR "install test: ${h} includes a private header or names libdvbpsi")
  endif()
endforeach()
if(PYTHON)  # the module is installed with the package and imports from there alone
  file(GLOB_RECURSE module ${prefix}/lib/python3/dist-packages/signts*.so)
  if(NOT module)
    message(FATAL_ERROR "install test: the Python module is not installed")
  endif()
  step("import the installed module" ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/lib/python3/dist-packages
       ${PYTHON} -c "import signts, sys\nassert signts.__file__.startswith(sys.argv[1]), signts.__file__\nprint(signts.__version__)"
       ${prefix})  # newlines, not ';': step() passes its arguments on as a CMake list
  string(STRIP "${step_out}" py_version)
endif()
step("installed signts --version" ${prefix}/bin/signts --version)
expect("${step_out}" "^signts [0-9]+\\.[0-9]+\\.[0-9]+")
string(REGEX MATCH "^signts ([0-9.]+)" _ "${step_out}")
set(cli_version ${CMAKE_MATCH_1})
file(READ ${prefix}/lib/pkgconfig/signts.pc pc)
expect("${pc}" "\nVersion: ${cli_version}\n")  # one version: project() in CMakeLists.txt
if(PYTHON AND NOT py_version STREQUAL cli_version)
  message(FATAL_ERROR "install test: the module says ${py_version}, signts --version ${cli_version}")
endif()
# The chart writer is a plugin under <libdir>/signts, found from the installed binary.
step("installed signts bitrate --plot" ${prefix}/bin/signts bitrate ${SOURCE_DIR}/samples/broadcast_cbr.ts
     --plot ${WORK_DIR}/chart.png)
file(READ ${WORK_DIR}/chart.png png_head LIMIT 8 HEX)
expect("${png_head}" "^89504e470d0a1a0a$")

# Configure against the prefix only: no package registry, no build tree.
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
step("configure samples/cpp" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/samples/cpp -B ${samples_build} -G ${GENERATOR}
     -DCMAKE_CXX_COMPILER=${CXX} ${launcher} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix}
     -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
file(READ ${samples_build}/CMakeCache.txt cache)
expect("${cache}" "signts_DIR:PATH=${prefix}/lib/cmake/signts")
step("build samples/cpp" ${CMAKE_COMMAND} --build ${samples_build})

step("01_encode" ${samples_build}/01_encode ${SOURCE_DIR}/samples/sgg_essen.pose v2)
expect("${step_out}" "codec v2: [1-9][0-9]* access units")
expect("${step_out}" "rate: [0-9.]+ kbit/s")
step("02_mux_to_ts" ${samples_build}/02_mux_to_ts ${SOURCE_DIR}/samples/broadcast_cbr.ts
     ${SOURCE_DIR}/samples/sgg_essen.pose ${WORK_DIR}/signed.ts)
expect("${step_out}" "motion on PID 0x[0-9A-F]+, [1-9][0-9]* PES")
step("03_demux_decode" ${samples_build}/03_demux_decode ${WORK_DIR}/signed.ts)
expect("${step_out}" "^# [1-9][0-9]* frames from PID")
expect("${step_out}" "\n0 [0-9.]+ (-|-?[0-9.]+ -?[0-9.]+ -?[0-9.]+)\n")

# signts::ts alone brings neither libpng nor cairo; signts::report brings cairo.
set(consumer_build ${WORK_DIR}/consumer)
step("configure tests/install/consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${consumer_build}
     -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} ${launcher} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix}
     -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
step("build tests/install/consumer" ${CMAKE_COMMAND} --build ${consumer_build})
step("signts::ts program needs no libpng or cairo" ${CMAKE_COMMAND} -DPROGRAM=${consumer_build}/ts_only
     -DREADELF=${READELF} -DLDD=${LDD} -DSAMPLE=${SOURCE_DIR}/samples/broadcast_cbr.ts
     -P ${SOURCE_DIR}/tests/report/check_needed.cmake)
step("chart through signts::report" ${consumer_build}/chart ${SOURCE_DIR}/samples/broadcast_cbr.ts ${WORK_DIR}/c.svg)
expect("${step_out}" "[1-9][0-9]* series in ")
file(READ ${WORK_DIR}/c.svg svg LIMIT 4000)
expect("${svg}" "<desc>0x[0-9A-F]+ [a-z]+: average [0-9.]+ kbit/s")
execute_process(COMMAND ${READELF} -d ${consumer_build}/chart OUTPUT_VARIABLE chart_needed)
expect("${chart_needed}" "NEEDED[^\n]*libcairo")

# The pkg-config file alone is enough to build and link a program too.
find_program(PKG_CONFIG pkg-config)
if(PKG_CONFIG)
  step("pkg-config signts" ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${prefix}/lib/pkgconfig
       ${PKG_CONFIG} --cflags --libs signts)
  string(STRIP "${step_out}" flags)
  separate_arguments(flags UNIX_COMMAND "${flags}")
  step("build 01_encode with pkg-config" ${CXX} ${SOURCE_DIR}/samples/cpp/01_encode.cpp -o ${WORK_DIR}/01_pc ${flags})
  step("01_encode (pkg-config)" ${WORK_DIR}/01_pc)
  expect("${step_out}" "250 frames .*codec v3")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
