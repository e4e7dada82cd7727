# Measuring a compiled model against references: DORY's golden activations and
# the float model (OpenCV DNN heads, wren's float executor per layer). Kept
# out of the compiler so that compiling never needs OpenCV DNN; OpenCV DNN
# itself is in the OpenCV plugin (plugins/), loaded by OpenCvReference.
add_library(wren_evaluation src/golden.cpp src/golden_stages.cpp src/layer_checks.cpp src/float_reference.cpp src/ptq_accuracy.cpp src/network_input.cpp)
target_include_directories(wren_evaluation PUBLIC include)
target_link_libraries(wren_evaluation PUBLIC wren_frontend wren_formats wren_runtime wren_ir wren_perception wren_base
                      PRIVATE fmt::fmt wren_warnings)

add_library(wren_evaluation_opencv OBJECT src/opencv/float_net.cpp)
set_target_properties(wren_evaluation_opencv PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(wren_evaluation_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(wren_evaluation_opencv PRIVATE wren_base opencv_core opencv_dnn wren_warnings)
