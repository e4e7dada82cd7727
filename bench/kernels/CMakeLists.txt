add_executable(wren_kernels_bench conv2d_bench.cpp other_bench.cpp)
target_link_libraries(wren_kernels_bench PRIVATE wren_kernels benchmark::benchmark Threads::Threads wren_warnings)
# The persistent host team shared with the kernel tests.
target_include_directories(wren_kernels_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/kernels)
