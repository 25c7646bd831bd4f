# libFuzzer targets, one per reader of outside bytes (configured only with
# -DWC_FUZZ=ON and clang; scripts/fuzz builds, seeds and runs them).
# Each links the components it reads with, instrumented like the target.

# wc_fuzz(NAME SOURCES x.cc DEPS wc_component... [DEFINES ...])
function(wc_fuzz name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;DEFINES" ${ARGN})
  add_executable(fuzz_${name} ${A_SOURCES})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(fuzz_${name} PRIVATE ${A_DEPS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE ${A_DEFINES})
  set_property(GLOBAL APPEND PROPERTY WC_FUZZ_TARGETS fuzz_${name})
endfunction()

wc_fuzz(sequence_csv SOURCES sequence_csv_fuzz.cc DEPS wc_data)
wc_fuzz(model_file SOURCES model_file_fuzz.cc DEPS wc_model)
wc_fuzz(tflite SOURCES tflite_fuzz.cc DEPS wc_vision)
wc_fuzz(camera_file SOURCES camera_file_fuzz.cc DEPS wc_vision)
wc_fuzz(camera_table SOURCES camera_table_fuzz.cc DEPS wc_vision)
wc_fuzz(visual_csv SOURCES visual_csv_fuzz.cc DEPS wc_motion)
wc_fuzz(npy SOURCES npy_fuzz.cc DEPS wc_formats)
wc_fuzz(batch_plan SOURCES batch_plan_fuzz.cc DEPS wc_batch)

# The `convert --from` readers: format name, the files an input splits into,
# and what is passed to the reader ("" = the folder holding them).
function(wc_fuzz_format name format files inputs)
  wc_fuzz(${name} SOURCES format_fuzz.cc DEPS wc_formats
    DEFINES "WC_FUZZ_FORMAT=\"${format}\"" "WC_FUZZ_FILES=${files}" "WC_FUZZ_INPUTS=${inputs}")
endfunction()
wc_fuzz_format(epic_fields epic-fields "\"P01_01.json\",\"keypoints.csv\"" "\"P01_01.json\",\"keypoints.csv\"")
wc_fuzz_format(hot3d hot3d
  "\"metadata.json\",\"headset_trajectory.csv\",\"umetrack_hand_pose_trajectory.jsonl\",\"umetrack_hand_user_profile.json\",\"mps/slam/online_calibration.jsonl\",\"masks/mask_hand_pose_available.csv\",\"masks/mask_headset_pose_available.csv\""
  "\"\"")
wc_fuzz_format(aria_mps aria-mps
  "\"closed_loop_trajectory.csv\",\"wrist_and_palm_poses.csv\",\"online_calibration.jsonl\""
  "\"closed_loop_trajectory.csv\",\"wrist_and_palm_poses.csv\",\"online_calibration.jsonl\"")
wc_fuzz_format(wilor wilor "\"out/frame_000001.json\",\"out/frame_000002.json\"" "\"out\"")
wc_fuzz_format(hawor hawor "\"cam_space/0/0_2.json\",\"cam_space/1/1_2.json\"" "\"cam_space\"")
wc_fuzz_format(tum tum "\"trajectory.txt\"" "\"trajectory.txt\"")
wc_fuzz_format(colmap_images colmap "\"images.txt\"" "\"images.txt\"")
wc_fuzz_format(taco taco "\"seq/egocentric_frame_extrinsic.npy\",\"keypoints.csv\"" "\"seq\",\"keypoints.csv\"")

get_property(_fuzz GLOBAL PROPERTY WC_FUZZ_TARGETS)
add_custom_target(fuzzers DEPENDS ${_fuzz})
