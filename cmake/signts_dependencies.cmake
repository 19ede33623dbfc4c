# SPDX-License-Identifier: MIT
# Every external dependency is found here, once. scripts/install-deps.sh installs them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DVBPSI REQUIRED IMPORTED_TARGET libdvbpsi)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# cairo draws the charts (report/) and the captions (render/), and writes and reads
# every PNG (its PNG functions, over libpng): there is no other PNG code in the tree.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-png cairo-svg)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
if(SIGNTS_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(SIGNTS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
