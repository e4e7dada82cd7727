# Hostile input: every reader on truncated, bit-flipped, oversized and empty
# files, the fuzz regressions replayed, and the CLI's exit codes on bad files.
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)
wren_add_test(wren_hostile_tests text_readers_test.cpp model_readers_test.cpp image_test.cpp regressions_test.cpp)
target_link_libraries(wren_hostile_tests PRIVATE wren_fuzz_targets wren_fuzz_inputs wren_frontend wren_formats
                      wren_backend wren_runtime onnx_proto protobuf::libprotobuf)
target_compile_definitions(wren_hostile_tests PRIVATE WREN_HOSTILE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)
