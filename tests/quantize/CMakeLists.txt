wren_add_test(wren_quantize_tests
  float_model_test.cpp
  ranges_test.cpp
  quantize_test.cpp
  accuracy_test.cpp
  image_test.cpp)
# White-box tests of the float graph and executor read the front end's private headers.
target_include_directories(wren_quantize_tests PRIVATE ${PROJECT_SOURCE_DIR}/compiler/frontend/src)
target_link_libraries(wren_quantize_tests PRIVATE wren_frontend wren_formats wren_ir onnx_proto protobuf::libprotobuf)
