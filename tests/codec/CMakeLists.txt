# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_codec_tests
  baf_test.cpp
  bone_set_test.cpp
  evaluate_test.cpp
  generator_test.cpp
  quantize_test.cpp
  rotation_test.cpp
  skeleton_test.cpp
  stream_test.cpp
  v1_test.cpp)
target_link_libraries(signts_codec_tests PRIVATE signts::codec)
