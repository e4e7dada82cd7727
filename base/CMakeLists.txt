add_library(wren_base src/error.cpp src/data_path.cpp src/atomic_file.cpp)
target_include_directories(wren_base PUBLIC include)
# An installed wren finds its own data at this path relative to its binary.
file(RELATIVE_PATH WREN_EXE_TO_DATA_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/wren)
target_compile_definitions(wren_base PRIVATE WREN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           WREN_EXE_TO_DATA_DIR="${WREN_EXE_TO_DATA_DIR}")
target_link_libraries(wren_base PUBLIC fmt::fmt PRIVATE wren_warnings)
