find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

# The overlay renderer (app/render/): OSMesa, OpenCV and LCM stay PRIVATE, its headers show Eigen
# and our own types only. The only target that links OSMesa. pkg_check_modules' imported targets
# are local to the folder that finds them unless GLOBAL, hence PkgConfig::LCM found again if need be.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
if(NOT TARGET PkgConfig::LCM)
  pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
endif()
add_library(dynzone_render
  render/camera_model.cpp
  render/demo_scene.cpp
  render/image_io.cpp
  render/osmesa_renderer.cpp
  render/overlay_sink.cpp
  render/render_scene.cpp
  render/video.cpp
)
target_include_directories(dynzone_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_render
  PUBLIC dynzone_robot dynzone_safety Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio PkgConfig::OSMESA
          dynzone_lcmtypes PkgConfig::LCM Threads::Threads dynzone_warnings)

add_library(dynzone_app
  cli.cpp
  cmd_robot.cpp
  cmd_sim.cpp
  cmd_calibrate.cpp
  cmd_task.cpp
  cmd_zones.cpp
  cmd_session.cpp
  cmd_render.cpp
  scenario.cpp
  session_setup.cpp
  session_observer.cpp
  cmd_replay.cpp
  session_video.cpp
)
target_include_directories(dynzone_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_app
  PUBLIC dynzone_robot dynzone_safety dynzone_sim
  PRIVATE dynzone_bridge dynzone_render dynzone_calibration dynzone_perception dynzone_telemetry CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp dynzone_warnings)
target_compile_definitions(dynzone_app PRIVATE DYNZONE_DATA_DIR="${DYNZONE_DATA_DIR}")

add_executable(dynzone main.cpp)
target_link_libraries(dynzone PRIVATE dynzone_app dynzone_warnings)
set_target_properties(dynzone PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
