# The vision benchmark: per-stage milliseconds and end-to-end frames per second
# of the hand front end on a 1080p video (included by bench/CMakeLists.txt).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_executable(vision_bench ${CMAKE_CURRENT_LIST_DIR}/vision_bench.cc)
set_target_properties(vision_bench PROPERTIES OUTPUT_NAME wristcompass-vision-bench
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(vision_bench PRIVATE ${PROJECT_SOURCE_DIR}/src ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vision_bench PRIVATE wristcompass ${OpenCV_LIBS})
