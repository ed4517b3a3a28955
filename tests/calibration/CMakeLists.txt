find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)

# Ground-truth renderer shared by the calibration tests (and compiled into the benchmark).
add_library(dynzone_calibration_synthetic STATIC synthetic_scene.cpp)
target_include_directories(dynzone_calibration_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_calibration_synthetic PUBLIC dynzone_calibration PRIVATE opencv_core opencv_imgproc dynzone_warnings)

dynzone_add_test(calibration_tag_detector_test SOURCES tag_detector_test.cpp
                 LIBS dynzone_calibration dynzone_calibration_synthetic)
dynzone_add_test(calibration_extrinsics_test SOURCES extrinsics_test.cpp
                 LIBS dynzone_calibration dynzone_calibration_synthetic)
dynzone_add_test(calibration_pose_estimation_test SOURCES pose_estimation_test.cpp
                 LIBS dynzone_calibration dynzone_calibration_synthetic)
dynzone_add_test(calibration_intrinsics_test SOURCES intrinsics_test.cpp
                 LIBS dynzone_calibration dynzone_calibration_synthetic opencv_core opencv_calib3d)
dynzone_add_test(calibration_files_test SOURCES board_test.cpp calibration_file_test.cpp robot_pose_file_test.cpp
                 LIBS dynzone_calibration)
dynzone_add_test(calibration_wizard_test SOURCES wizard_test.cpp
                 LIBS dynzone_calibration dynzone_calibration_synthetic opencv_core opencv_imgcodecs)

# Synthetic calibration sessions as LCM logs (robot states + images), for the --robot-log and
# --live tests; lcm-logplayer and lcm-logger are the live peers.
find_program(LCM_LOGGER lcm-logger REQUIRED)
find_program(LCM_LOGPLAYER lcm-logplayer REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
add_library(dynzone_calibration_session STATIC synthetic_session.cpp)
target_include_directories(dynzone_calibration_session PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(dynzone_calibration_session PRIVATE DYNZONE_DATA_DIR="${DYNZONE_DATA_DIR}"
                                                                DYNZONE_THIRD_PARTY_DIR="${DYNZONE_THIRD_PARTY_DIR}"
                                                                DYNZONE_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(dynzone_calibration_session
  PUBLIC dynzone_calibration_synthetic dynzone_calibration dynzone_robot dynzone_lcmtypes
  PRIVATE dynzone_perception opencv_core opencv_imgproc opencv_imgcodecs dynzone_warnings)
dynzone_add_test(calibration_robot_log_test SOURCES robot_log_test.cpp
                 LIBS dynzone_calibration_session dynzone_perception opencv_core opencv_imgcodecs)
dynzone_add_test(calibration_live_capture_test THREADS SOURCES live_capture_test.cpp
                 LIBS dynzone_calibration_session PkgConfig::LCM)
target_compile_definitions(calibration_live_capture_test PRIVATE LCM_LOGGER="${LCM_LOGGER}" LCM_LOGPLAYER="${LCM_LOGPLAYER}")
add_dependencies(calibration_live_capture_test dynzone)  # runs the command with Enter presses on stdin
dynzone_add_test(calibration_cmd_calibrate_test SOURCES cmd_calibrate_test.cpp
                 LIBS dynzone_app dynzone_calibration dynzone_calibration_session nlohmann_json::nlohmann_json
                      opencv_core opencv_imgcodecs)
