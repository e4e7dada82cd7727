wren_add_test(wren_postproc_tests
  round_trip_test.cpp
  equivalence_test.cpp
  corrupt_test.cpp
  decode_nemo_test.cpp
  report_test.cpp
  parameters_test.cpp
  resolve_test.cpp)
target_link_libraries(wren_postproc_tests PRIVATE wren_runtime wren_backend wren_frontend
                      wren_formats wren_perception wren_schema)

# `wren compile --manifest` then `wren run --tof` on the NEMO plan: the whole
# chain from the CLI, checked by run_cli.cmake.
if(DEFINED ENV{WREN_DATA_DIR})
  set(WREN_POSTPROC_DATA $ENV{WREN_DATA_DIR})
else()
  set(WREN_POSTPROC_DATA ${PROJECT_SOURCE_DIR}/../shared)
endif()
foreach(input golden camera)
  add_test(NAME postproc_cli_run_${input}
           COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DSOURCE=${PROJECT_SOURCE_DIR}
                   -DDATA=${WREN_POSTPROC_DATA} -DINPUT=${input}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_${input}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
endforeach()
