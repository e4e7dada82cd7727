# Replay throughput (camera frames/s, JPEG decoding included) on the four
# recorded flights, fast mode. Goal: >= 300 frames/s on the 2-core machine.
add_executable(wren_replay_bench replay_bench.cpp)
target_link_libraries(wren_replay_bench PRIVATE wren_replay wren_backend wren_frontend benchmark::benchmark
                      wren_warnings)
