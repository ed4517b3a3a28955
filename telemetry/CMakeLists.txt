find_package(Threads REQUIRED)

# Telemetry on LCM (telemetry.hpp lists the channels): a bounded ring and a worker thread, so the
# session loop never waits on the bus. LCM and the generated types stay private.
add_library(dynzone_telemetry telemetry.cpp)
target_include_directories(dynzone_telemetry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_telemetry
  PUBLIC dynzone_robot dynzone_safety Eigen3::Eigen
  PRIVATE dynzone_lcmtypes PkgConfig::LCM Threads::Threads dynzone_warnings)
