# Readers and writers of data files: DORY golden activations, ToF CSV logs,
# images, TOML manifests.
file(GLOB WREN_FORMATS_SRC CONFIGURE_DEPENDS src/*.cpp)
if(WREN_FORMATS_SRC)
  add_library(wren_formats ${WREN_FORMATS_SRC})
  target_include_directories(wren_formats PUBLIC include)
  target_include_directories(wren_formats SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(wren_formats PUBLIC wren_base wren_perception opencv_core opencv_imgcodecs tomlplusplus::tomlplusplus
                        PRIVATE wren_warnings)
else()
  add_library(wren_formats INTERFACE)
endif()
