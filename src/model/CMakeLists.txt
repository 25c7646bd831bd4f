# Models: libtorch only in the training files; inference runs the fused path.
find_package(Torch REQUIRED)
wc_component(model
  SOURCES model.cc model_file.cc weights.cc torch_nets.cc trainer.cc train.cc gru_grad.cc online.cc
          default_model.cc output_filter.cc train_summary.cc
  DEPS wc_features wc_data wc_geometry wc_version nlohmann_json::nlohmann_json ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
wc_test(model_test SOURCES model_test.cc DEPS wc_model)
wc_test(gru_grad_test SOURCES gru_grad_test.cc DEPS wc_model)
set_source_files_properties(default_model.cc PROPERTIES
  COMPILE_DEFINITIONS WC_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/models/default.wcm")
