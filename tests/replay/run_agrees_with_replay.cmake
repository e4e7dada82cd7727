# `wren run --tof --manifest M` and `wren replay --manifest M` on a plan
# compiled with other post nodes agree on the first camera frame of flight
# O0: both take M's parameters (runtime::resolve_perception), here a 500 mm
# ToF range that caps d_C (the plan says 4000 mm). Before they shared the
# precedence, run let the plan win and replay the manifest. (cmake -P)
#   WREN  the wren executable   SOURCE  the repository root
#   DATA  the data root         WORK    a scratch folder
cmake_minimum_required(VERSION 3.19)  # string(JSON)
set(flight "${DATA}/data/flights/O0")
if(NOT EXISTS "${flight}/state_ToF.csv")
  message(FATAL_ERROR "reference data missing under ${DATA} (set WREN_DATA_DIR)")
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(plan "${WORK}/nemo.wplan")
execute_process(COMMAND "${WREN}" compile --manifest "${SOURCE}/models/nemo-dronet.toml"
                        -o "${plan}" -q
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren compile --manifest: exit ${code}: ${err}")
endif()
set(manifest "${WORK}/short_range.toml")
file(WRITE "${manifest}" "[model]
file = \"models/nemo-dronet/model_int.onnx\"
dialect = \"nemo\"
[outputs]
quantum = 0.0003
[local_perception]
max_range_mm = 500
")

# The first camera frame in time.
file(GLOB jpegs RELATIVE "${flight}/images" "${flight}/images/*.jpeg")
list(SORT jpegs COMPARE NATURAL)
list(GET jpegs 0 first)
string(REGEX REPLACE "\\.jpeg$" "" t "${first}")

execute_process(COMMAND "${WREN}" run "${plan}" --input "${flight}/images/${first}"
                        --tof "${flight}/state_ToF.csv" --time-ms ${t} --manifest "${manifest}"
                        --perception fused --mode fast --format json
                RESULT_VARIABLE code OUTPUT_VARIABLE run_json ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren run: exit ${code}: ${err}")
endif()
string(JSON source GET "${run_json}" quantum_source)
if(NOT source STREQUAL manifest)
  message(FATAL_ERROR "wren run took its quantum from '${source}', not the manifest")
endif()

execute_process(COMMAND "${WREN}" replay "${plan}" "${flight}" -o "${WORK}/replay" --mode fused
                        --manifest "${manifest}" --max-frames 1 --threads 1 -q
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren replay: exit ${code}: ${err}")
endif()
file(STRINGS "${WORK}/replay/commands.csv" rows)
list(GET rows 0 header)
list(GET rows 1 row)
string(REPLACE "," ";" header "${header}")
string(REPLACE "," ";" row "${row}")

function(csv_value name out_var)
  list(FIND header ${name} i)
  if(i LESS 0)
    message(FATAL_ERROR "commands.csv has no column ${name}: ${header}")
  endif()
  list(GET row ${i} v)
  set(${out_var} "${v}" PARENT_SCOPE)
endfunction()

string(JSON raw_steering GET "${run_json}" outputs 0)
string(JSON raw_collision GET "${run_json}" outputs 1)
foreach(pair "x_dmax;x_dmax" "d_c_mm;d_c_mm" "agreement;agreement" "raw_steering;"
             "raw_collision;")
  list(GET pair 0 column)
  csv_value(${column} replayed)
  if(column STREQUAL "raw_steering" OR column STREQUAL "raw_collision")
    set(ran "${${column}}")
  else()
    string(JSON ran GET "${run_json}" ${column})
  endif()
  if(NOT ran STREQUAL replayed)
    message(FATAL_ERROR "${column}: wren run ${ran}, wren replay ${replayed}")
  endif()
endforeach()
csv_value(d_c_mm d_c)
if(d_c GREATER 500)
  message(FATAL_ERROR "d_C ${d_c} mm: the manifest's 500 mm range was not applied")
endif()
