# libFuzzer targets (clang only): one executable fuzz_<target> per reader, and
# wren_fuzz_seeds, which writes their seed corpora (see README.md). Added by the
# top-level CMakeLists when WREN_FUZZ=ON; combine with
# -DWREN_SANITIZE=address,undefined.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WREN_FUZZ needs clang (CC=clang CXX=clang++)")
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)

set(WREN_FUZZ_TARGETS onnx_import plan_bind tof_csv dory_golden manifest target_toml fusion_table image)
foreach(target ${WREN_FUZZ_TARGETS})
  add_executable(fuzz_${target} src/libfuzzer_entry.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE WREN_FUZZ_TARGET=${target})
  target_link_libraries(fuzz_${target} PRIVATE wren_fuzz_targets wren_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(wren_fuzz_seeds seeds/make_seeds.cpp)
target_link_libraries(wren_fuzz_seeds PRIVATE wren_fuzz_inputs wren_fuzz_targets wren_warnings)
# The generated corpora: build/fuzz/seeds/<target>/.
add_custom_target(fuzz_seeds
                  COMMAND wren_fuzz_seeds ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/seeds
                  DEPENDS wren_fuzz_seeds
                  COMMENT "Writing the fuzz seed corpora")
add_custom_target(fuzz_all DEPENDS fuzz_seeds)
foreach(target ${WREN_FUZZ_TARGETS})
  add_dependencies(fuzz_all fuzz_${target})
endforeach()
