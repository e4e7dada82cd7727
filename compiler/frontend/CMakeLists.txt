# ONNX import and dialect lowering (NEMO, Quantlab, float + post-training quantization).
file(GLOB WREN_FRONTEND_SRC CONFIGURE_DEPENDS src/*.cpp)
if(WREN_FRONTEND_SRC)
  add_library(wren_frontend ${WREN_FRONTEND_SRC})
  target_include_directories(wren_frontend PUBLIC include)
  target_link_libraries(wren_frontend PUBLIC wren_ir wren_formats PRIVATE onnx_proto protobuf::libprotobuf Eigen3::Eigen wren_warnings)
else()
  add_library(wren_frontend INTERFACE)
endif()
