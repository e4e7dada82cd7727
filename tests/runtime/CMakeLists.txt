# Emulated hardware: memories and DMA.
wren_add_test(wren_runtime_hw_tests memory_test.cpp dma_test.cpp)
target_link_libraries(wren_runtime_hw_tests PRIVATE wren_runtime)
