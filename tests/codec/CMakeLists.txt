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
# frozen (scripts/v4-train-contexts.sh made it at d9715b3; the kept revision-4
# golden stream guards every entry). This checks that the training still runs
# on the real clips with this build and that it trains at least 90 % of the
# same contexts (the encoder has not drifted from what the table fits).
# Skipped (exit 2) without ../shared/data/motion.
if(SIGNTS_BUILD_TOOLS)
  add_test(NAME v4.context_training_runs_and_agrees
           COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/v4-train-contexts.sh" --check "${CMAKE_BINARY_DIR}")
  set_tests_properties(v4.context_training_runs_and_agrees PROPERTIES SKIP_RETURN_CODE 2 TIMEOUT 300)
endif()
