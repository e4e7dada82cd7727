# Included by the float-path CLI tests (cmake -P): `wren compile
# pulp_dronet_v2.onnx --calib` into ${WORK}/dronet_v2.wplan. Sets `model` and
# `plan`; fails when the reference data or any of `required_paths` is missing.
#   WREN  the wren executable   DATA  the data root   WORK  a scratch folder
set(model "${DATA}/models/pulp-dronet-v2/pulp_dronet_v2.onnx")
foreach(path "${model}" "${DATA}/data/calibration" ${required_paths})
  if(NOT EXISTS "${path}")
    message(FATAL_ERROR "reference data missing: ${path} (set WREN_DATA_DIR)")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK}")
set(plan "${WORK}/dronet_v2.wplan")
execute_process(COMMAND "${WREN}" compile "${model}" --calib "${DATA}/data/calibration"
                        -o "${plan}" -q
                RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren compile --calib: exit ${code}: ${err}")
endif()
