# wren emit: the emitted C application, built for the host (threads) and for
# rv32imc under QEMU, must print the outputs and every layer of the runtime's
# emulate mode (what `wren run --dump` writes) bit for bit. The projects and
# their builds are kept in this build folder, so a re-run only rebuilds what
# changed. Without make, cc, riscv64-unknown-elf-gcc or qemu-system-riscv32
# the tests fail and say which is missing (scripts/install-deps.sh).
wren_add_test(wren_emitter_tests emit_app_test.cpp emit_errors_test.cpp emit_kernels_test.cpp emit_post_test.cpp
              emit_gvsoc_test.cpp gvsoc_calibration_test.cpp gvsoc_hyper_test.cpp)
target_link_libraries(wren_emitter_tests PRIVATE wren_emitter wren_runtime wren_formats wren_evaluation fmt::fmt)
# hyper_chunks.h: the GVSoC HyperRAM driver's pure logic, tested on the host.
target_include_directories(wren_emitter_tests PRIVATE ${PROJECT_SOURCE_DIR}/emitter/target/shim/gvsoc)
add_dependencies(wren_emitter_tests wren)
target_compile_definitions(wren_emitter_tests PRIVATE
  WREN_CLI="$<TARGET_FILE:wren>"
  WREN_EMIT_WORK="${CMAKE_CURRENT_BINARY_DIR}/work")
