# The `wristcompass` Python module (pybind11, Debian's /usr/bin/python3) and
# its unittest suite, run by CTest with PYTHONPATH at the built module.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with NumPy for the module")
find_package(Python3 COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "python/: pybind11-dev or python3-dev missing (run scripts/setup); "
                  "the Python module is not built")
  return()
endif()

pybind11_add_module(wristcompass_py MODULE wristcompass_py.cc py_data.cc py_model.cc
  py_vision.cc py_motion.cc py_pipeline.cc)
set_target_properties(wristcompass_py PROPERTIES
  OUTPUT_NAME wristcompass
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(wristcompass_py PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(wristcompass_py PRIVATE wristcompass)

add_test(NAME python_unittest
  COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests -v)
set_tests_properties(python_unittest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;WC_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared"
  TIMEOUT 120 LABELS "external;real-data")
if(TARGET wristcompass_cli)
  set_property(TEST python_unittest APPEND PROPERTY ENVIRONMENT "WC_CLI=$<TARGET_FILE:wristcompass_cli>")
endif()

# The example of examples/python/README.md: a real Aria clip to a plot (needs python3-matplotlib). On
# clip-001907 the camera turns about 176 degrees (COLMAP): the yaw must span 150-209, and the example
# must exit 0.
add_test(NAME python_example_video_to_plot
  COMMAND bash -c "out=$(\"$0\" \"$@\" 2>&1); rc=$?; echo \"$out\"; [ $rc = 0 ] && echo \"$out\" | grep -Eq '150 frames; yaw, pitch, roll span (1[5-9][0-9]|20[0-9])[.]'"
          ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/video_to_plot.py
          ${PROJECT_SOURCE_DIR}/../shared/data/hot3d_clips/clip-001907.mp4
          ${CMAKE_BINARY_DIR}/python/clip-001907_rotation.png --fov 100)
set_tests_properties(python_example_video_to_plot PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  TIMEOUT 300 LABELS "external;real-data")
