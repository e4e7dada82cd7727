add_library(wren_base src/error.cpp src/data_path.cpp src/atomic_file.cpp)
target_include_directories(wren_base PUBLIC include)
target_compile_definitions(wren_base PRIVATE WREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wren_base PUBLIC fmt::fmt PRIVATE wren_warnings)
