# Kernels depend on nothing of wren but the header-only parts of base.
file(GLOB WREN_KERNELS_SRC CONFIGURE_DEPENDS src/*.cpp src/host/*.cpp)
add_library(wren_kernels ${WREN_KERNELS_SRC})
target_include_directories(wren_kernels PUBLIC include)
target_link_libraries(wren_kernels PRIVATE wren_warnings)
