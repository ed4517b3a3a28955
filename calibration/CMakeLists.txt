find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(apriltag REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

# Tag detection and pose, intrinsics, camera-to-robot extrinsics, hand-eye, calibration files.
# OpenCV, AprilTag and yaml-cpp stay PRIVATE: public headers show Eigen and our own types only.
# Calibration sessions (robot_log, live_feed) also use, privately: the robot model's forward
# kinematics, the LCM message types with their checked decoders, the event-log reader and liblcm.
add_library(dynzone_calibration
  board.cpp
  calibration_file.cpp
  camera_info_file.cpp
  camera_intrinsics.cpp
  extrinsics.cpp
  image.cpp
  intrinsics_calibration.cpp
  live_feed.cpp
  pose_estimation.cpp
  robot_log.cpp
  robot_pose_file.cpp
  tag_detector.cpp
  wizard.cpp
  detail/lcm_messages.cpp
  detail/least_squares.cpp
  detail/yaml_strict.cpp
)
target_include_directories(dynzone_calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_calibration
  PUBLIC Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d apriltag::apriltag yaml-cpp
          dynzone_robot dynzone_lcmtypes dynzone_perception PkgConfig::LCM Threads::Threads dynzone_warnings)
