find_package(Threads REQUIRED)

# The robot over drake-franka-driver's LCM protocol: the session's plant for a real Panda
# (lcm_panda.hpp) and the simulated driver process that speaks the protocol without one
# (driver_sim.hpp). LCM, the generated types and Bullet stay private.
add_library(dynzone_bridge panda_protocol.cpp lcm_panda.cpp driver_sim.cpp)
target_include_directories(dynzone_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_bridge
  PUBLIC dynzone_robot Eigen3::Eigen
  PRIVATE dynzone_robot_bullet dynzone_lcmtypes dynzone_perception PkgConfig::LCM Threads::Threads dynzone_warnings)
