# `wren` on bad files: each gives its documented exit code (README, "Exit
# codes") and exactly one stderr line naming the file.
set(_hostile_check ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.cmake)
function(wren_hostile_cli name exit_code content)
  # ARGN: the wren arguments, BAD standing for the bad file.
  add_test(NAME hostile.cli.${name}
           COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DNAME=${name} "-DCONTENT=${content}"
                   -DEXIT=${exit_code} "-DARGS=${ARGN}" -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${_hostile_check})
endfunction()
wren_hostile_cli(check_corrupt_onnx 4 "this is not protobuf \\x01\\x02" check BAD)
wren_hostile_cli(check_empty_onnx 4 "" check BAD)
wren_hostile_cli(check_missing_onnx 3 "" check /nonexistent/wren/model.onnx)
wren_hostile_cli(report_corrupt_plan 7 "WPLN garbage that is no flatbuffer" report BAD)
wren_hostile_cli(report_empty_plan 7 "" report BAD)
wren_hostile_cli(perceive_malformed_tof 5 "1000,0,0\\n12,1,zero\\n" perceive --tof BAD --frame 0 --steering 0 --collision 0)
wren_hostile_cli(perceive_empty_tof 5 "" perceive --tof BAD --frame 0 --steering 0 --collision 0)
