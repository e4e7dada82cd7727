# Emulated GAP8: cluster team, memories, DMA, and the plan executor.
file(GLOB WREN_RUNTIME_SRC CONFIGURE_DEPENDS src/*.cpp)
if(WREN_RUNTIME_SRC)
  add_library(wren_runtime ${WREN_RUNTIME_SRC})
  target_include_directories(wren_runtime PUBLIC include)
  target_link_libraries(wren_runtime PUBLIC wren_kernels wren_base wren_schema wren_perception Threads::Threads PRIVATE wren_warnings)
else()
  add_library(wren_runtime INTERFACE)
endif()
