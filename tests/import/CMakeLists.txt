# SPDX-License-Identifier: MIT
signts_add_test_binary(signts_import_tests
  bvh_reader_test.cpp
  bvh_export_test.cpp
  pose_export_test.cpp
  pose_reader_test.cpp
  json_reader_test.cpp
  rig_map_test.cpp
  rig_guess_test.cpp
  retarget_test.cpp
  clip_filters_test.cpp
  importer_test.cpp
  real_data_test.cpp)
target_link_libraries(signts_import_tests PRIVATE signts::import)
