# Outside formats: one file per family, a shared parsing layer, the registry.
wc_component(formats
  SOURCES io_util.cc hand_model.cc hot3d.cc aria_mps.cc epic_fields.cc taco.cc
          hand_demos.cc trajectories.cc registry.cc
  DEPS wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_test(hot3d_test SOURCES hot3d_test.cc DEPS wc_formats LABELS real-data)
wc_test(aria_mps_test SOURCES aria_mps_test.cc DEPS wc_formats LABELS real-data)
wc_test(epic_taco_test SOURCES epic_taco_test.cc DEPS wc_formats)
wc_test(outputs_test SOURCES outputs_test.cc DEPS wc_formats)
