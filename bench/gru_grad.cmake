# The GRU gradient benchmark: one epoch of forward + backward, the hand-written
# BPTT against libtorch autograd (included by bench/CMakeLists.txt).
add_executable(gru_grad_bench ${CMAKE_CURRENT_LIST_DIR}/gru_grad_bench.cc)
set_target_properties(gru_grad_bench PROPERTIES OUTPUT_NAME wristcompass-gru-grad-bench
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(gru_grad_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(gru_grad_bench PRIVATE wristcompass ${CMAKE_DL_LIBS})
