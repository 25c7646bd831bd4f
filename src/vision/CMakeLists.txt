# vision: RGB frames -> both hands' 21 joints in the camera frame, on the
# MediaPipe Hands models (tflite reader, XNNPACK executor, pipeline, lifting).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(FlatBuffers REQUIRED CONFIG)
find_path(XNNPACK_INCLUDE_DIR xnnpack.h REQUIRED)
find_library(XNNPACK_LIBRARY NAMES XNNPACK REQUIRED)
find_library(PTHREADPOOL_LIBRARY NAMES pthreadpool REQUIRED)
find_path(CPUINFO_INCLUDE_DIR cpuinfo.h REQUIRED)  # LimitXnnKernelsToAvx2
find_library(CPUINFO_LIBRARY NAMES cpuinfo REQUIRED)

# The shipped int8 ranges of the landmark model, compiled in.
set(WC_INT8_RANGES_FILE ${PROJECT_SOURCE_DIR}/models/hand_landmark_full_int8.json)
file(READ ${WC_INT8_RANGES_FILE} WC_INT8_RANGES_JSON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${WC_INT8_RANGES_FILE})
configure_file(shipped_int8_ranges.cc.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_int8_ranges.cc @ONLY)

wc_component(vision
  SOURCES model_files.cc tflite_model.cc xnn_executor.cc roi.cc palm_detector.cc
          hand_landmarker.cc camera.cc camera_table.cc lifting.cc hand_tracker.cc frame_io.cc extract.cc
          hand_sides.cc hand_mask.cc int8.cc landmark_agreement.cc
          ${CMAKE_CURRENT_BINARY_DIR}/shipped_int8_ranges.cc
  DEPS wc_data wc_geometry nlohmann_json::nlohmann_json ${OpenCV_LIBS} ${XNNPACK_LIBRARY} ${CPUINFO_LIBRARY} ${PTHREADPOOL_LIBRARY} Threads::Threads)
target_include_directories(wc_vision PRIVATE ${XNNPACK_INCLUDE_DIR} ${CPUINFO_INCLUDE_DIR})
# flatbuffers is header-only here (the low-level Table API).
target_include_directories(wc_vision PRIVATE
  $<TARGET_PROPERTY:flatbuffers::flatbuffers,INTERFACE_INCLUDE_DIRECTORIES>)

wc_test(vision_tflite_test SOURCES tflite_model_test.cc DEPS wc_vision)
wc_test(vision_pipeline_test SOURCES pipeline_test.cc DEPS wc_vision LABELS real-data)
wc_test(vision_extract_test SOURCES extract_test.cc DEPS wc_vision)
wc_test(vision_int8_test SOURCES int8_test.cc DEPS wc_vision)
wc_test(vision_int8_clip_test SOURCES int8_clip_test.cc DEPS wc_vision
  LABELS real-data slow)
wc_test(vision_camera_table_test SOURCES camera_table_test.cc DEPS wc_vision)

# The ATen oracle is for tests only: it stays out of libwristcompass.
find_package(Torch REQUIRED)
add_library(wc_vision_oracle STATIC aten_executor.cc)
target_include_directories(wc_vision_oracle PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(wc_vision_oracle PUBLIC wc_vision ${TORCH_LIBRARIES})
wc_test(vision_agreement_test SOURCES executor_agreement_test.cc DEPS wc_vision_oracle)
