# dynzone_render: the offscreen overlay renderer (docs/rendering.md). OSMesa, OpenCV and LCM stay
# PRIVATE, its headers show Eigen and our own types only; the only target that links OSMesa.
# pkg_check_modules' imported targets are local to the folder that finds them unless GLOBAL,
# hence PkgConfig::LCM found again if need be.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
if(NOT TARGET PkgConfig::LCM)
  pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
endif()
add_library(dynzone_render
  camera_model.cpp
  demo_scene.cpp
  image_io.cpp
  osmesa_renderer.cpp
  overlay_sink.cpp
  render_scene.cpp
  video.cpp
)
target_include_directories(dynzone_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_render
  PUBLIC dynzone_core dynzone_robot Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio PkgConfig::OSMESA
          dynzone_lcmtypes PkgConfig::LCM Threads::Threads dynzone_warnings)
