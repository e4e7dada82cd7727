# Target description, cycle model, tiler, memory planner and plan writer.
file(GLOB WREN_BACKEND_SRC CONFIGURE_DEPENDS src/*.cpp)
if(WREN_BACKEND_SRC)
  add_library(wren_backend ${WREN_BACKEND_SRC})
else()
  add_library(wren_backend INTERFACE)
endif()
target_include_directories(wren_backend INTERFACE include)
