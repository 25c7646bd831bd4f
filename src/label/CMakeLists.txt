# label: camera rotation labels for a video by structure-from-motion (Debian's
# COLMAP run as a subprocess), hands masked by the vision front end; a visual
# track anchored to its keyframes.
find_package(OpenCV 4 REQUIRED COMPONENTS features2d)
wc_component(label
  SOURCES label.cc colmap_runner.cc sift_matches.cc
  DEPS wc_vision wc_formats wc_geometry opencv_features2d)

# The test's independent rotation estimate uses OpenCV's KLT (video module).
find_package(OpenCV 4 REQUIRED COMPONENTS video)
wc_test(label_test SOURCES label_test.cc DEPS wc_label)
wc_test(label_colmap_test SOURCES label_colmap_test.cc DEPS wc_label opencv_video
  LABELS external real-data slow PROPERTIES TIMEOUT 600)
wc_test(sift_matches_test SOURCES sift_matches_test.cc DEPS wc_label)
