# Models: libtorch only in the training files; inference runs the fused path.
find_package(Torch REQUIRED)
wc_component(model
  SOURCES model.cc model_file.cc weights.cc torch_nets.cc trainer.cc train.cc gru_grad.cc online.cc
          default_model.cc output_filter.cc train_summary.cc
  DEPS wc_features wc_data wc_geometry wc_version nlohmann_json::nlohmann_json ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
wc_test(model_test SOURCES model_test.cc DEPS wc_model)
# The trained GRU's tests share one model, trained once by a CTest fixture.
set(_wc_trained ${CMAKE_BINARY_DIR}/testdata/trained_model.wcm)
add_executable(trained_model_fixture trained_model_fixture.cc)
target_include_directories(trained_model_fixture PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(trained_model_fixture PRIVATE wc_model GTest::gtest GTest::gtest_main)
add_test(NAME TrainedModelFixture COMMAND trained_model_fixture)
set_tests_properties(TrainedModelFixture PROPERTIES FIXTURES_SETUP wc_trained_model
  ENVIRONMENT WC_TRAINED_MODEL=${_wc_trained})
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/testdata)
wc_test(trained_model_test SOURCES trained_model_test.cc DEPS wc_model
  PROPERTIES FIXTURES_REQUIRED wc_trained_model ENVIRONMENT WC_TRAINED_MODEL=${_wc_trained})
wc_test(gru_grad_test SOURCES gru_grad_test.cc DEPS wc_model)
set_source_files_properties(default_model.cc PROPERTIES
  COMPILE_DEFINITIONS WC_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/models/default.wcm")
wc_test(fps_test SOURCES fps_test.cc DEPS wc_model SLOW_CASES "^FrameRate[.]GruTrainedAt30")
