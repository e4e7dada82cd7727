# Target description, cycle model, tiler, memory planner, plan writer and report.
file(GLOB WREN_BACKEND_SRC CONFIGURE_DEPENDS src/*.cpp src/tiling/*.cpp)
add_library(wren_backend ${WREN_BACKEND_SRC})
target_include_directories(wren_backend PUBLIC include)
target_link_libraries(wren_backend
  PUBLIC wren_ir wren_kernels wren_base wren_schema wren_perception
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json opencv_core opencv_imgproc
          opencv_imgcodecs wren_warnings)
