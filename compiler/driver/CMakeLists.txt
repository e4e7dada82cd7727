# The compile driver: model file + options -> plan bytes through the front
# end's and the back end's named passes (wren::compiler::compile).
file(GLOB WREN_DRIVER_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(wren_driver ${WREN_DRIVER_SRC})
target_include_directories(wren_driver PUBLIC include)
target_link_libraries(wren_driver PUBLIC wren_frontend wren_backend wren_formats wren_ir wren_schema
                      PRIVATE fmt::fmt wren_warnings)
