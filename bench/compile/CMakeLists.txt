# Compile time of PULP-Dronet (synthetic graph, and the real NEMO / Quantlab
# ONNX through the compile driver). Goal: under 2 s on the 2-core machine.
add_executable(wren_compile_bench compile_bench.cpp ${PROJECT_SOURCE_DIR}/tests/backend/test_graphs.cpp)
target_include_directories(wren_compile_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/backend)
target_link_libraries(wren_compile_bench PRIVATE wren_driver benchmark::benchmark wren_warnings)
