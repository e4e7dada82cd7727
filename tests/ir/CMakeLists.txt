wren_add_test(wren_ir_tests ir_test.cpp)
target_link_libraries(wren_ir_tests PRIVATE wren_ir)
