# Issue 7's goal, measured as a user would: `wren compile pulp_dronet_v2.onnx
# --calib` and `wren accuracy PLAN` on every held-out image (the Himax frames
# and the flights' camera frames, never a calibration image), cmake -P.
# Steering RMSE and collision MAE <= 0.02, CNN class (eta 0.1) equal on >= 99 %.
#   WREN  the wren executable   DATA  the data root   WORK  a scratch folder
cmake_minimum_required(VERSION 3.19)  # string(JSON)
file(GLOB flight_images LIST_DIRECTORIES true "${DATA}/data/flights/*/images")
if(NOT flight_images)
  message(FATAL_ERROR "no flight images under ${DATA}/data/flights (set WREN_DATA_DIR)")
endif()
set(required_paths "${DATA}/data/himax-frames")
include("${CMAKE_CURRENT_LIST_DIR}/compile_float_plan.cmake")
execute_process(COMMAND "${WREN}" accuracy "${plan}" --float "${model}"
                        --images "${DATA}/data/himax-frames" ${flight_images}
                        --no-layers --format json --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE json ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "wren accuracy: exit ${code}: ${err}")
endif()
string(JSON images GET "${json}" images)
string(JSON rmse GET "${json}" steering_rmse)
string(JSON collision GET "${json}" collision_mae)
string(JSON agreement GET "${json}" decision_agreement)
string(JSON differ GET "${json}" decisions_differ)
message(STATUS "${images} held-out images: steering RMSE ${rmse}, collision MAE ${collision}, "
               "class agreement ${agreement} (${differ} differ)")
if(images LESS 800)
  message(FATAL_ERROR "${images} images: the held-out set has 834")
endif()
if(rmse GREATER 0.02 OR collision GREATER 0.02 OR agreement LESS 0.99)
  message(FATAL_ERROR "goal missed: steering RMSE ${rmse} (<= 0.02), collision MAE "
                      "${collision} (<= 0.02), class agreement ${agreement} (>= 0.99)")
endif()
