# The integer graph IR, its text form, passes and the untiled reference executor.
file(GLOB WREN_IR_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(wren_ir ${WREN_IR_SRC})
target_include_directories(wren_ir PUBLIC include)
target_link_libraries(wren_ir PUBLIC wren_kernels wren_base PRIVATE wren_warnings)
