# The plan executor: golden models, random networks, corrupt plans, counters.
wren_add_test(wren_exec_tests golden_test.cpp random_net_test.cpp corrupt_plan_test.cpp counters_test.cpp
  plan_cores_test.cpp kernel_table_test.cpp dory_suite_test.cpp dory_golden_test.cpp golden_stages_test.cpp)
target_link_libraries(wren_exec_tests PRIVATE wren_runtime wren_backend wren_frontend wren_evaluation wren_formats wren_ir)
# The ops of DORY's suite (Pad, AveragePool, 1-D dilated convs, Softmax) on synthetic ONNX models.
wren_add_test(wren_nemo_ops_tests nemo_ops_test.cpp nemo_wide_add_test.cpp)
target_link_libraries(wren_nemo_ops_tests PRIVATE wren_runtime wren_backend wren_frontend wren_evaluation wren_formats wren_ir onnx_proto protobuf::libprotobuf)
# Activations in L3: layers in row bands on random networks with a small L2.
wren_add_test(wren_l3_activation_tests l3_activation_test.cpp)
target_link_libraries(wren_l3_activation_tests PRIVATE wren_runtime wren_backend wren_emitter wren_ir)
