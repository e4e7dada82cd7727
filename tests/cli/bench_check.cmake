# Runs `wren compile` then `wren bench` in both modes (cmake -P) and checks
# the JSON report; then an invalid --iterations gives one usage error line.
#   WREN   the wren executable
#   MODEL  the NEMO model_int.onnx
#   WORK   scratch folder
include(${CMAKE_CURRENT_LIST_DIR}/../common/cli_expect.cmake)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${WREN}" compile "${MODEL}" -o "${WORK}/nemo.wplan" RESULT_VARIABLE code
                ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren compile: exit ${code}: ${err}")
endif()

foreach(mode default emulate fast)
  set(args bench "${WORK}/nemo.wplan" --iterations 3 --warmup 1 --format json)
  if(NOT mode STREQUAL "default")
    list(APPEND args --mode ${mode})
  endif()
  execute_process(COMMAND "${WREN}" ${args} RESULT_VARIABLE code OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "wren ${args}: exit ${code}: ${err}")
  endif()
  string(JSON got_mode GET "${out}" mode)
  string(JSON median GET "${out}" median_ms)
  string(JSON min GET "${out}" min_ms)
  string(JSON max GET "${out}" max_ms)
  string(JSON iterations GET "${out}" iterations)
  set(want ${mode})
  if(mode STREQUAL "default")
    set(want emulate)
  endif()
  if(NOT got_mode STREQUAL want)
    message(FATAL_ERROR "${mode}: mode '${got_mode}', expected '${want}'")
  endif()
  if(NOT iterations EQUAL 3)
    message(FATAL_ERROR "${mode}: iterations ${iterations}, expected 3")
  endif()
  if(NOT median GREATER 0 OR min GREATER median OR median GREATER max)
    message(FATAL_ERROR "${mode}: expected 0 < min <= median <= max, got ${min} ${median} ${max}")
  endif()
  message(STATUS "${mode}: ${got_mode} median ${median} ms")
endforeach()

execute_process(COMMAND "${WREN}" bench "${WORK}/nemo.wplan" --iterations 0 RESULT_VARIABLE code
                ERROR_VARIABLE err)
if(NOT code EQUAL 2)
  message(FATAL_ERROR "--iterations 0: exit ${code}, expected 2 (usage): ${err}")
endif()
wren_expect_one_error_line("${err}" "--iterations")
