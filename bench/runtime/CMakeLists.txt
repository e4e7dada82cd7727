# wren fast / emulate vs OpenCV DNN float inference of PULP-Dronet, same run.
add_executable(wren_runtime_bench runtime_vs_opencv.cpp)
target_link_libraries(wren_runtime_bench PRIVATE wren_runtime wren_backend wren_frontend wren_evaluation wren_formats
                      opencv_core opencv_dnn fmt::fmt wren_warnings)
