# `wren bench` on the compiled NEMO PULP-Dronet: JSON keys, the default mode
# (emulate, as `wren run`), --mode fast, and a usage error.
set(_bench_check ${CMAKE_CURRENT_SOURCE_DIR}/bench_check.cmake)
add_test(NAME cli.bench.nemo_dronet
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DMODEL=${_nemo}/model_int.onnx
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bench -P ${_bench_check})
