# The CLI: main.cc plus one cmd_<name>.cc per subcommand (self-registering).
file(GLOB WC_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(wristcompass_cli main.cc video_options.cc motion_options.cc ${WC_CLI_COMMANDS})
set_target_properties(wristcompass_cli PROPERTIES OUTPUT_NAME wristcompass
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(wristcompass_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(wristcompass_cli PRIVATE wristcompass CLI11::CLI11 nlohmann_json::nlohmann_json)

# The CLI end to end: the contract on bad input (cli_test), real footage
# (cli_footage_test), COLMAP labels (cli_colmap_test), batch locally
# (batch_test, serial: it schedules onto every core) and on a real
# single-node Slurm cluster (batch_slurm_test).
function(wc_cli_test name)
  wc_test(${name} SOURCES ${name}.cc DEPS wc_vision wc_motion nlohmann_json::nlohmann_json ${ARGN})
  target_compile_definitions(${name} PRIVATE WC_CLI="$<TARGET_FILE:wristcompass_cli>")
  add_dependencies(${name} wristcompass_cli)
endfunction()
wc_cli_test(cli_test SLOW_CASES "^Cli[.]SimulateTrainPredictEval$")
# Every case of cli_footage_test decodes real clips with the hand models (over
# 30 s under the sanitizers) but the EPIC frame folder's.
wc_cli_test(cli_footage_test LABELS real-data
  SLOW_CASES "^(Cli[.](ExtractAndRun|VisualTrack)|CamerasCli|VisualCli)[.]?")
wc_cli_test(cli_colmap_test LABELS external real-data slow PROPERTIES TIMEOUT 600)
wc_cli_test(batch_test LABELS real-data slow PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)
wc_cli_test(batch_slurm_test LABELS external real-data slow PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)
