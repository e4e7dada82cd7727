wren_add_test(wren_replay_tests flight_test.cpp replay_test.cpp)
target_link_libraries(wren_replay_tests PRIVATE wren_replay wren_backend wren_frontend)
target_include_directories(wren_replay_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(wren_replay_tests PRIVATE ${OpenCV_LIBS})

# `wren run --tof` and `wren replay` resolve the perception the same way.
if(DEFINED ENV{WREN_DATA_DIR})
  set(WREN_REPLAY_DATA $ENV{WREN_DATA_DIR})
else()
  set(WREN_REPLAY_DATA ${PROJECT_SOURCE_DIR}/../shared)
endif()
add_test(NAME replay_cli_run_agrees_with_replay
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DDATA=${WREN_REPLAY_DATA} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_agree
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_agrees_with_replay.cmake)
