# Benchmarks: programs that print figures (never timed unit tests).
add_executable(wristcompass_bench model_bench.cc)
set_target_properties(wristcompass_bench PROPERTIES OUTPUT_NAME wristcompass-bench
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(wristcompass_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(wristcompass_bench PRIVATE WC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wristcompass_bench PRIVATE wristcompass)
# Other benchmark programs register in their own files.
file(GLOB WC_BENCH_EXTRA CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${WC_BENCH_EXTRA})
  include(${f})
endforeach()
