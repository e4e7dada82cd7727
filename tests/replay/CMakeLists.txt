wren_add_test(wren_replay_tests flight_test.cpp replay_test.cpp)
target_link_libraries(wren_replay_tests PRIVATE wren_replay wren_backend wren_frontend)
target_include_directories(wren_replay_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(wren_replay_tests PRIVATE ${OpenCV_LIBS})
