# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_codec_tests
  baf_test.cpp
  bone_set_test.cpp
  evaluate_test.cpp
  generator_test.cpp
  quantize_test.cpp
  rotation_test.cpp
  skeleton_test.cpp
  stream_decoder_test.cpp
  stream_test.cpp
  v1_test.cpp
  v2_codec_test.cpp
  v2_golden_test.cpp
  v2_malformed_test.cpp
  v2_tables_test.cpp
  v3_codec_test.cpp
  v3_golden_test.cpp
  v3_lzfg_test.cpp
  v3_malformed_test.cpp
  v4_codec_test.cpp
  v4_golden_test.cpp
  v4_loss_test.cpp
  v4_malformed_test.cpp
  v4_range_coder_test.cpp)
target_link_libraries(signts_codec_tests PRIVATE signts::codec)
# The v2/v3 tests reach the internal frame syntax and the LZFG coder.
target_include_directories(signts_codec_tests PRIVATE ${PROJECT_SOURCE_DIR}/codec/src)
# The normative table of v4 revision 4 (codec/src/v4/v4_context_init.inc) is
# what scripts/v4-train-contexts.sh makes from the real clips with this build:
# a change to the codec that moves the table must regenerate it. Skipped
# (exit 2) without ../shared/data/motion.
if(SIGNTS_BUILD_TOOLS)
  add_test(NAME v4.context_table_is_reproducible
           COMMAND bash -c "out=$(mktemp) && '${PROJECT_SOURCE_DIR}/scripts/v4-train-contexts.sh' '${CMAKE_BINARY_DIR}' \"$out\" 2>/dev/null; rc=$?; [ $rc -eq 0 ] || exit $rc; cmp \"$out\" '${PROJECT_SOURCE_DIR}/codec/src/v4/v4_context_init.inc'; r=$?; rm -f \"$out\"; exit $r")
  set_tests_properties(v4.context_table_is_reproducible PROPERTIES SKIP_RETURN_CODE 2 TIMEOUT 300)
endif()
