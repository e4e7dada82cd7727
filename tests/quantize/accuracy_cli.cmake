# `wren compile pulp_dronet_v2.onnx --calib` then `wren accuracy PLAN --float
# ... --images <Himax frames> --tof state_ToF.csv --frame 10 --format json` in
# fast and in emulate mode (cmake -P): the JSON keys exist, and both modes,
# bit-exact by contract, report identical numbers.
#   WREN  the wren executable   DATA  the data root   WORK  a scratch folder
cmake_minimum_required(VERSION 3.19)  # string(JSON)
set(tof "${DATA}/data/flights/O0/state_ToF.csv")
set(required_paths "${tof}" "${DATA}/data/himax-frames")
include("${CMAKE_CURRENT_LIST_DIR}/compile_float_plan.cmake")

function(accuracy_json mode out_var)
  execute_process(COMMAND "${WREN}" accuracy "${plan}" --float "${model}"
                          --images "${DATA}/data/himax-frames" --tof "${tof}" --frame 10
                          --mode ${mode} --format json --quiet
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "wren accuracy --mode ${mode}: exit ${code}: ${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

accuracy_json(fast fast_json)
accuracy_json(emulate emulate_json)
foreach(key steering_rmse collision_mae decision_agreement command_agreement steering_mae
            command_images images mean_sweep_agreement)
  string(JSON fast_value ERROR_VARIABLE missing GET "${fast_json}" ${key})
  if(missing)
    message(FATAL_ERROR "no key '${key}' in: ${fast_json}")
  endif()
  string(JSON emulate_value GET "${emulate_json}" ${key})
  if(NOT fast_value STREQUAL emulate_value)
    message(FATAL_ERROR "${key}: fast ${fast_value}, emulate ${emulate_value}")
  endif()
endforeach()
string(JSON images GET "${fast_json}" images)
string(JSON command_images GET "${fast_json}" command_images)
if(NOT images EQUAL 9 OR NOT command_images EQUAL 9)
  message(FATAL_ERROR "images ${images}, command_images ${command_images}: expected 9 Himax frames")
endif()
string(JSON layers LENGTH "${fast_json}" layers)
if(NOT layers EQUAL 14)
  message(FATAL_ERROR "${layers} layers with an SQNR, expected 14")
endif()
string(JSON mode GET "${emulate_json}" mode)
if(NOT mode STREQUAL "emulate")
  message(FATAL_ERROR "mode ${mode}, expected emulate")
endif()
string(JSON rmse GET "${fast_json}" steering_rmse)
if(rmse GREATER 0.05 OR rmse EQUAL 0)
  message(FATAL_ERROR "steering RMSE ${rmse} on the Himax frames: expected in (0, 0.05]")
endif()

# --flight-tof: every camera frame of a flight is paired with a ToF frame.
file(GLOB frames "${DATA}/data/flights/A0/images/*.jpeg")
list(LENGTH frames frame_count)
execute_process(COMMAND "${WREN}" accuracy "${plan}" --float "${model}"
                        --images "${DATA}/data/flights/A0/images" --flight-tof --no-layers
                        --format json --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE flight_json ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren accuracy --flight-tof: exit ${code}: ${err}")
endif()
string(JSON images GET "${flight_json}" images)
string(JSON command_images GET "${flight_json}" command_images)
if(frame_count EQUAL 0 OR NOT images EQUAL frame_count OR NOT command_images EQUAL frame_count)
  message(FATAL_ERROR "--flight-tof on A0: ${images} images, ${command_images} with ToF, "
                      "expected ${frame_count}")
endif()

# `wren run` on the plan (no manifest, no post nodes) decodes with the plan's
# own per-row output scales, not the 0.0006 default of the integer dialects.
execute_process(COMMAND "${WREN}" run "${plan}" --input "${DATA}/data/himax-frames/frame_2.pgm"
                        --mode fast --format json
                RESULT_VARIABLE code OUTPUT_VARIABLE run_json ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren run: exit ${code}: ${err}")
endif()
string(JSON source GET "${run_json}" quantum_source)
string(JSON quantum GET "${run_json}" quantum)
string(JSON collision_quantum GET "${run_json}" collision_quantum)
if(NOT source STREQUAL "plan output scale" OR quantum STREQUAL collision_quantum)
  message(FATAL_ERROR "wren run: quanta ${quantum} / ${collision_quantum} from '${source}', "
                      "expected the plan's two row scales: ${run_json}")
endif()
