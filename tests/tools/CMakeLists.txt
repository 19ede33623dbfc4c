# SPDX-License-Identifier: MIT
# CLI cases: run the real signts binary in a scratch directory.
signts_add_test_binary(signts_cli_tests
  cli_codec_test.cpp
  cli_import_test.cpp
  cli_output_faults_test.cpp)
target_link_libraries(signts_cli_tests PRIVATE signts::codec nlohmann_json::nlohmann_json)
add_dependencies(signts_cli_tests signts)
