# The landmark benchmark: the lite model and the int8 full model against the
# float32 full model on the same tracked crops of real videos (accuracy and
# speed side by side); also makes the int8 activation ranges (--calibrate).
add_executable(landmark_bench ${CMAKE_CURRENT_LIST_DIR}/landmark_bench.cc)
set_target_properties(landmark_bench PROPERTIES OUTPUT_NAME wristcompass-landmark-bench
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(landmark_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(landmark_bench PRIVATE wristcompass)
