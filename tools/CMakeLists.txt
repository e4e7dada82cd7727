add_subdirectory(wren)
