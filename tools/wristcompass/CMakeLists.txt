# The CLI: main.cc plus one cmd_<name>.cc per subcommand (self-registering).
file(GLOB WC_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(wristcompass_cli main.cc video_options.cc motion_options.cc ${WC_CLI_COMMANDS})
set_target_properties(wristcompass_cli PROPERTIES OUTPUT_NAME wristcompass
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(wristcompass_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(wristcompass_cli PRIVATE wristcompass CLI11::CLI11 nlohmann_json::nlohmann_json)

wc_test(cli_test SOURCES cli_test.cc DEPS wc_vision wc_motion nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE WC_CLI="$<TARGET_FILE:wristcompass_cli>"
  WC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test wristcompass_cli)

# batch end to end, a real single-node Slurm cluster among them (serial: it
# schedules onto every core).
wc_test(batch_test SOURCES batch_test.cc DEPS wc_vision nlohmann_json::nlohmann_json
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)
target_compile_definitions(batch_test PRIVATE WC_CLI="$<TARGET_FILE:wristcompass_cli>")
add_dependencies(batch_test wristcompass_cli)

# --cameras on real HD-EPIC clips (skipped when ../shared/data/hdepic is absent).
wc_test(cli_cameras_test SOURCES cli_cameras_test.cc DEPS wc_vision nlohmann_json::nlohmann_json
  PROPERTIES TIMEOUT 600)
target_compile_definitions(cli_cameras_test PRIVATE WC_CLI="$<TARGET_FILE:wristcompass_cli>")
add_dependencies(cli_cameras_test wristcompass_cli)
