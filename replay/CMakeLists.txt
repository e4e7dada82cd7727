# Flight replay: recorded camera + ToF frames through the CNN plan and the
# perception nodes, to commands.csv, an annotated video and plots.
file(GLOB WREN_REPLAY_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(wren_replay ${WREN_REPLAY_SRC})
target_include_directories(wren_replay PUBLIC include)
target_include_directories(wren_replay SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(wren_replay PUBLIC wren_base wren_perception wren_formats wren_runtime Threads::Threads
                      PRIVATE ${OpenCV_LIBS} fmt::fmt wren_warnings)
