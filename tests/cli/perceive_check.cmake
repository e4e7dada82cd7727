# Runs `wren perceive` for a CTest case (cmake -P), checking what add_test
# alone cannot: the exit code, the number of output rows, the error line.
#   WREN      the wren executable
#   TOF       a state_ToF.csv
#   CHECK     all_frames | error
#   EXIT      expected exit code (CHECK=error)
#   TEXT      substring the one-line error must contain (CHECK=error)
#   EXTRA     further arguments, ';'-separated
#   TRUNCATE  if set, run on a copy of TOF cut to this many lines
include(${CMAKE_CURRENT_LIST_DIR}/../common/cli_expect.cmake)
if(DEFINED TRUNCATE)
  file(STRINGS "${TOF}" lines)
  list(SUBLIST lines 0 ${TRUNCATE} lines)
  list(JOIN lines "\n" text)
  set(copy "${CMAKE_CURRENT_BINARY_DIR}/perceive_truncated_${TRUNCATE}.csv")
  file(WRITE "${copy}" "${text}\n")
  set(TOF "${copy}")
endif()
execute_process(COMMAND "${WREN}" perceive --tof "${TOF}" ${EXTRA}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(CHECK STREQUAL "all_frames")
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "exit code ${code}: ${err}")
  endif()
  file(STRINGS "${TOF}" csv_lines)
  list(LENGTH csv_lines n_lines)
  math(EXPR frames "${n_lines} / 65")
  string(REGEX MATCHALL "\n" newlines "${out}")
  list(LENGTH newlines rows)
  if(NOT rows EQUAL frames OR frames EQUAL 0)
    message(FATAL_ERROR "${rows} output rows for ${frames} frames")
  endif()
  math(EXPR last "${frames} - 1")
  if(NOT out MATCHES "\"frame\":${last},")
    message(FATAL_ERROR "no row for the last frame ${last}")
  endif()
  message(STATUS "${frames} frames")
else()
  if(NOT code EQUAL EXIT)
    message(FATAL_ERROR "exit code ${code}, expected ${EXIT}: ${err}")
  endif()
  wren_expect_one_error_line("${err}" "${TEXT}")
endif()
