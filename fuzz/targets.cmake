# The fuzz target functions (wren_fuzz_targets) and the valid inputs they
# start from (wren_fuzz_inputs), as libraries: linked by the libFuzzer
# executables (fuzz/CMakeLists.txt, WREN_FUZZ=ON) and by tests/hostile, which
# replays fuzz/regressions in every build. Included from both; defined once.
if(NOT TARGET wren_fuzz_targets)
  set(_wren_fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
  file(GLOB _wren_fuzz_src CONFIGURE_DEPENDS ${_wren_fuzz_dir}/src/*.cpp)
  list(REMOVE_ITEM _wren_fuzz_src ${_wren_fuzz_dir}/src/libfuzzer_entry.cpp)
  add_library(wren_fuzz_targets STATIC ${_wren_fuzz_src})
  target_include_directories(wren_fuzz_targets PUBLIC ${_wren_fuzz_dir}/include)
  target_link_libraries(wren_fuzz_targets PUBLIC wren_frontend wren_formats wren_backend wren_runtime wren_base
                        PRIVATE wren_warnings)

  add_library(wren_fuzz_inputs STATIC ${_wren_fuzz_dir}/seeds/valid_inputs.cpp)
  target_include_directories(wren_fuzz_inputs PUBLIC ${_wren_fuzz_dir}/seeds
                             PRIVATE ${PROJECT_SOURCE_DIR}/tests/frontend ${PROJECT_SOURCE_DIR}/tests/exec)
  target_link_libraries(wren_fuzz_inputs PUBLIC wren_base
                        PRIVATE wren_backend wren_formats wren_ir onnx_proto protobuf::libprotobuf opencv_core
                                opencv_imgcodecs wren_warnings)
endif()
