# Compiles the NEMO PULP-Dronet, rewrites its L1 budget to 1000 bytes through
# flatc's JSON form and expects `wren run` to exit 7 with one line; then
# compiles it for a copy of the GAP8 target with 4 cores and expects a plain
# `wren run` to use 4 cores and give the golden outputs.
#   WREN, FLATC  the executables;  SCHEMA  schema/plan.fbs
#   TARGET  models/targets/gap8.toml;  MODEL, INPUT  the NEMO model and input.txt
#   WORK    scratch folder
include(${CMAKE_CURRENT_LIST_DIR}/../common/cli_expect.cmake)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(run_ok)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${ARGN}: exit ${code}: ${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

run_ok("${WREN}" compile "${MODEL}" -o "${WORK}/nemo.wplan")
run_ok("${FLATC}" --json --strict-json --raw-binary --size-prefixed -o "${WORK}" "${SCHEMA}" --
       "${WORK}/nemo.wplan")
file(READ "${WORK}/nemo.json" json)
string(REGEX REPLACE "\"l1_budget_bytes\": [0-9]+" "\"l1_budget_bytes\": 1000" json "${json}")
file(WRITE "${WORK}/small_budget/nemo.json" "${json}")
run_ok("${FLATC}" -b --size-prefixed -o "${WORK}/small_budget" "${SCHEMA}"
       "${WORK}/small_budget/nemo.json")
# The JSON round trip alone keeps a plan that runs.
run_ok("${FLATC}" -b --size-prefixed -o "${WORK}" "${SCHEMA}" "${WORK}/nemo.json")
run_ok("${WREN}" run "${WORK}/nemo.wplan" --input "${INPUT}")

execute_process(COMMAND "${WREN}" run "${WORK}/small_budget/nemo.wplan" --input "${INPUT}"
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 7)
  message(FATAL_ERROR "tiles beyond the L1 budget: exit ${code}, expected 7 (invalid plan): ${err}")
endif()
wren_expect_one_error_line("${err}" "outside L1's tile budget (1000 of 64000 bytes)")

file(READ "${TARGET}" target)
string(REGEX REPLACE "\ncores = 8" "\ncores = 4" target "${target}")
file(WRITE "${WORK}/gap8-4core.toml" "${target}")
run_ok("${WREN}" compile "${MODEL}" --target "${WORK}/gap8-4core.toml" -o "${WORK}/nemo4.wplan")
run_ok("${WREN}" run "${WORK}/nemo4.wplan" --input "${INPUT}")
foreach(want "emulate mode, 4 cores" "outputs: -3415 -503")
  string(FIND "${out}" "${want}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "4-core plan: '${want}' not in: ${out}")
  endif()
endforeach()
