# motion: camera rotation from the static background (KLT corners, bearing
# vectors, RANSAC rotation) and its fusion with the hand model (an error-state
# Kalman filter and RTS smoother on SO(3)).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video calib3d)
find_package(Ceres 2 REQUIRED)
wc_component(motion
  SOURCES rotation_solver.cc view_prep.cc visual_rotation.cc keyframe_odometry.cc visual_track.cc
          fusion.cc anchor.cc
  DEPS wc_vision wc_data wc_geometry ${OpenCV_LIBS} Ceres::ceres)

wc_test(motion_test SOURCES motion_test.cc DEPS wc_motion PROPERTIES TIMEOUT 300)
wc_test(odometry_test SOURCES odometry_test.cc DEPS wc_motion
  SLOW_CASES "^KeyframeOdometry[.](FollowsAWalk|OfflineRefinement|ABlankedStretch)"
  PROPERTIES TIMEOUT 300)
