wren_add_test(wren_quantize_tests
  float_model_test.cpp
  ranges_test.cpp
  rounding_test.cpp
  channel_scales_test.cpp
  pooled_copies_test.cpp
  quantize_test.cpp
  accuracy_test.cpp
  image_test.cpp
  plan_exec_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/backend/plan_validator.cpp)
# White-box tests of the float graph and executor read the front end's private headers.
target_include_directories(wren_quantize_tests PRIVATE ${PROJECT_SOURCE_DIR}/compiler/frontend/src
                           ${PROJECT_SOURCE_DIR}/tests/backend)
target_link_libraries(wren_quantize_tests PRIVATE wren_frontend wren_evaluation wren_formats wren_ir wren_backend
                      wren_runtime wren_schema onnx_proto protobuf::libprotobuf Eigen3::Eigen)

# The CLI: `wren compile --calib` then `wren accuracy PLAN` in both runtime modes.
if(DEFINED ENV{WREN_DATA_DIR})
  set(WREN_QUANTIZE_DATA $ENV{WREN_DATA_DIR})
else()
  set(WREN_QUANTIZE_DATA ${PROJECT_SOURCE_DIR}/../shared)
endif()
add_test(NAME quantize_cli_accuracy
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DDATA=${WREN_QUANTIZE_DATA}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_accuracy
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_cli.cmake)
# Issue 7's goal on the whole held-out set, through the CLI and the runtime.
add_test(NAME quantize_cli_issue_goal
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DDATA=${WREN_QUANTIZE_DATA}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_goal
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/goal_cli.cmake)
