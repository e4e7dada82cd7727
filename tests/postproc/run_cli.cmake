# `wren compile --manifest models/nemo-dronet.toml`, then `wren run PLAN
# --input ... --tof state_ToF.csv --frame K --format json` (cmake -P).
#   WREN    the wren executable      SOURCE  the repository root
#   DATA    the data root            WORK    a scratch folder
#   INPUT   golden (the NEMO DORY input.txt) | camera (a 324x244 flight JPEG)
cmake_minimum_required(VERSION 3.19)  # string(JSON), quoted arguments not dereferenced
set(tof "${DATA}/data/flights/O0/state_ToF.csv")
if(NOT EXISTS "${tof}" OR NOT EXISTS "${DATA}/models/nemo-dronet/input.txt")
  message(FATAL_ERROR "reference data missing under ${DATA} (set WREN_DATA_DIR)")
endif()
file(MAKE_DIRECTORY "${WORK}")
set(plan "${WORK}/nemo.wplan")
execute_process(COMMAND "${WREN}" compile --manifest "${SOURCE}/models/nemo-dronet.toml"
                        -o "${plan}" -q
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren compile --manifest: exit ${code}: ${err}")
endif()

if(INPUT STREQUAL "golden")
  set(input "${DATA}/models/nemo-dronet/input.txt")
else()
  file(GLOB jpegs "${DATA}/data/flights/O0/images/*.jpeg")
  list(SORT jpegs)
  list(GET jpegs 0 input)
endif()

function(run_json mode out_var)
  execute_process(COMMAND "${WREN}" run "${plan}" --input "${input}" --tof "${tof}" --frame 10
                          --perception ${mode} --mode fast --format json
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "wren run --perception ${mode}: exit ${code}: ${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

foreach(mode fused global local)
  run_json(${mode} json)
  foreach(key x_dmax d_c_mm agreement yaw_rate_dps forward_mps steering collision outputs)
    string(JSON value ERROR_VARIABLE missing GET "${json}" ${key})
    if(missing)
      message(FATAL_ERROR "${mode}: no key '${key}' in: ${json}")
    endif()
  endforeach()
  string(JSON got_mode GET "${json}" perception_mode)
  if(NOT got_mode STREQUAL mode)
    message(FATAL_ERROR "perception_mode ${got_mode}, expected ${mode}")
  endif()
  string(JSON x_dmax GET "${json}" x_dmax)
  string(JSON d_c GET "${json}" d_c_mm)
  if(x_dmax LESS 0 OR x_dmax GREATER 7 OR d_c LESS 0)
    message(FATAL_ERROR "${mode}: x_dmax ${x_dmax}, d_c_mm ${d_c}")
  endif()
  set(${mode}_json "${json}")
endforeach()

string(JSON quantum_source GET "${fused_json}" quantum_source)
if(NOT quantum_source STREQUAL "plan")
  message(FATAL_ERROR "decode not taken from the plan (quantum_source ${quantum_source})")
endif()

if(INPUT STREQUAL "golden")
  # The golden FC outputs (out_layer14.txt): steering -3415 * 0.0006 clamped
  # to -1 (class right), collision sigmoid(-503 * 0.0006) = 0.4251.
  string(JSON s0 GET "${fused_json}" outputs 0)
  string(JSON s1 GET "${fused_json}" outputs 1)
  if(NOT s0 EQUAL -3415 OR NOT s1 EQUAL -503)
    message(FATAL_ERROR "outputs ${s0} ${s1}, expected -3415 -503")
  endif()
  string(JSON steering GET "${fused_json}" steering)
  string(JSON collision GET "${fused_json}" collision)
  if(steering LESS -1.00001 OR steering GREATER -0.99999)
    message(FATAL_ERROR "steering ${steering}, expected -1")
  endif()
  if(collision LESS 0.42505 OR collision GREATER 0.42515)
    message(FATAL_ERROR "collision ${collision}, expected sigmoid(-0.3018) = 0.4251")
  endif()
  string(JSON cnn_class GET "${fused_json}" cnn_class)
  if(NOT cnn_class STREQUAL "right")
    message(FATAL_ERROR "CNN class ${cnn_class}, expected right")
  endif()
  # Global law: yaw = θ·θ̇_t = -60 deg/s.
  string(JSON yaw GET "${global_json}" yaw_rate_dps)
  if(yaw LESS -60.0001 OR yaw GREATER -59.9999)
    message(FATAL_ERROR "global yaw ${yaw}, expected -60")
  endif()
endif()
# Local mode ignores the CNN: its class is straight.
string(JSON local_class GET "${local_json}" cnn_class)
if(NOT local_class STREQUAL "straight")
  message(FATAL_ERROR "local mode CNN class ${local_class}, expected straight")
endif()
message(STATUS "fused: ${fused_json}")
