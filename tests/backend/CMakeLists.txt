wren_add_test(wren_backend_tests
  test_graphs.cpp plan_validator.cpp calibration.cpp
  target_test.cpp cycle_model_test.cpp memory_planner_test.cpp compile_test.cpp plan_file_test.cpp
  calibration_test.cpp onnx_compile_test.cpp driver_test.cpp)
target_link_libraries(wren_backend_tests PRIVATE wren_backend wren_driver wren_schema wren_frontend nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_compile_definitions(wren_backend_tests PRIVATE WREN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
