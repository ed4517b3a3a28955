# OpenCV is the tests' independent oracle (cv::projectPoints, cv::undistortPoints) and reads back
# the written PNG and MP4 files. Tests that create an OSMesa context add ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)

dynzone_add_test(render_camera_model_test SOURCES camera_model_test.cpp
                 LIBS dynzone_render opencv_core opencv_calib3d)
dynzone_add_test(render_osmesa_renderer_test SOURCES osmesa_renderer_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp
                 LIBS dynzone_render opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
dynzone_add_test(render_video_test SOURCES video_test.cpp
                 LIBS dynzone_render opencv_core opencv_imgcodecs opencv_videoio)
dynzone_add_test(render_command_test SOURCES render_command_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp
                 LIBS dynzone_app opencv_core opencv_imgcodecs opencv_videoio)
# The sink's stream is received by a real LCM subscriber.
if(NOT TARGET PkgConfig::LCM)
  pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
endif()
dynzone_add_test(render_overlay_sink_test THREADS SOURCES overlay_sink_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_allocator.cpp
                 ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp
                 LIBS dynzone_render dynzone_lcmtypes dynzone_perception PkgConfig::LCM opencv_core opencv_imgcodecs opencv_videoio)
