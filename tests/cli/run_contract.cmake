# `wren run` and the plan's own contract: a plan whose tiles exceed its L1
# budget is refused at bind (exit 7, one line); a plan compiled for a 4-core
# target runs with no --cores.
add_test(NAME cli.run.plan_contract
         COMMAND ${CMAKE_COMMAND} -DWREN=$<TARGET_FILE:wren> -DFLATC=$<TARGET_FILE:flatbuffers::flatc>
                 -DSCHEMA=${PROJECT_SOURCE_DIR}/schema/plan.fbs
                 -DTARGET=${PROJECT_SOURCE_DIR}/models/targets/gap8.toml
                 -DMODEL=${_nemo}/model_int.onnx -DINPUT=${_nemo}/input.txt
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run_contract
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_contract_check.cmake)
