wren_add_test(wren_postproc_tests
  round_trip_test.cpp
  equivalence_test.cpp
  corrupt_test.cpp
  decode_nemo_test.cpp)
target_link_libraries(wren_postproc_tests PRIVATE wren_runtime wren_backend wren_frontend
                      wren_formats wren_perception wren_schema)
