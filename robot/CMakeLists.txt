find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)

add_library(dynzone_robot
  model.cpp
  urdf_loader.cpp
  dynamics.cpp
  kinematics.cpp
  trajectory.cpp
  tracking_controller.cpp
  plant.cpp
)
target_include_directories(dynzone_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_robot
  PUBLIC dynzone_core Eigen3::Eigen
  PRIVATE yaml-cpp urdfdom::urdfdom_model dynzone_warnings)
# The dynamics and kinematics are the hot path of every supervisor cycle.
set_source_files_properties(dynamics.cpp kinematics.cpp PROPERTIES COMPILE_OPTIONS "-O3")

# The Bullet plant: its own target so that Bullet stays private to it.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
add_library(dynzone_robot_bullet bullet_panda.cpp bullet_plant.cpp)
target_link_libraries(dynzone_robot_bullet PUBLIC dynzone_robot PRIVATE PkgConfig::BULLET dynzone_warnings)
