# `wren perceive` on every ToF frame of the recorded flights, and its errors.
if(DEFINED ENV{WREN_DATA_DIR})
  set(_wren_data "$ENV{WREN_DATA_DIR}")
else()
  set(_wren_data "${PROJECT_SOURCE_DIR}/../shared")
endif()
set(_perceive_check ${CMAKE_CURRENT_SOURCE_DIR}/perceive_check.cmake)
foreach(flight O0 O9 A0 R0)
  foreach(mode fused global local)
    add_test(NAME cli.perceive.all_frames.${flight}.${mode}
             COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren>
                     -DTOF=${_wren_data}/data/flights/${flight}/state_ToF.csv -DCHECK=all_frames
                     "-DEXTRA=--all-frames;--format;json;--mode;${mode};--steering;0.3;--collision;0.2;--manifest;${PROJECT_SOURCE_DIR}/models/nemo-dronet.toml"
                     -P ${_perceive_check})
  endforeach()
endforeach()
set(_o0 ${_wren_data}/data/flights/O0/state_ToF.csv)
add_test(NAME cli.perceive.bad_frame
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DTOF=${_o0} -DCHECK=error -DEXIT=2
                 "-DTEXT=--frame 400" "-DEXTRA=--frame;400;--steering;0;--collision;0"
                 -P ${_perceive_check})
add_test(NAME cli.perceive.truncated_file
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DTOF=${_o0} -DCHECK=error -DEXIT=5
                 "-DTEXT=:100: truncated frame 1" -DTRUNCATE=100
                 "-DEXTRA=--frame;0;--steering;0;--collision;0" -P ${_perceive_check})
add_test(NAME cli.perceive.missing_file
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DTOF=/nonexistent/state_ToF.csv
                 -DCHECK=error -DEXIT=3 "-DTEXT=/nonexistent/state_ToF.csv"
                 "-DEXTRA=--frame;0;--steering;0;--collision;0" -P ${_perceive_check})
add_test(NAME cli.perceive.bad_fusion_table
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DTOF=${_o0} -DCHECK=error -DEXIT=9
                 "-DTEXT=nemo-dronet.toml: unknown section ["
                 "-DEXTRA=--frame;0;--steering;0;--collision;0;--fusion-table;${PROJECT_SOURCE_DIR}/models/nemo-dronet.toml"
                 -P ${_perceive_check})
add_test(NAME cli.perceive.nearest_time
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DTOF=${_o0} -DCHECK=error -DEXIT=2
                 "-DTEXT=exactly one of" "-DEXTRA=--frame;0;--time-ms;56570;--mode;local"
                 -P ${_perceive_check})
