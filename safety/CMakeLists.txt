add_library(dynzone_safety
  task_generator.cpp
  stop_time.cpp
  separation.cpp
  static_zones.cpp
  ipopt_stop_time.cpp
  supervisor.cpp
)
target_include_directories(dynzone_safety PUBLIC ${PROJECT_SOURCE_DIR})
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_link_libraries(dynzone_safety PUBLIC dynzone_core dynzone_robot Eigen3::Eigen PRIVATE PkgConfig::IPOPT dynzone_warnings)
# Ipopt 3.11's headers trip our warnings; they stay confined to ipopt_stop_time.cpp.
set_source_files_properties(ipopt_stop_time.cpp PROPERTIES COMPILE_OPTIONS "-Wno-shadow;-Wno-old-style-cast;-Wno-pedantic")
