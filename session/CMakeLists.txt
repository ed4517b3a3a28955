find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# dynzone_session: the spine of every session (`sim`, `replay`, `live`): one loop over a plant,
# a human source and the supervisor, with its observers; the metrics accumulated as it runs, the
# series recorder and the files a session writes (docs/architecture.md).
add_library(dynzone_session
  metrics.cpp
  series_files.cpp
  session.cpp
)
target_include_directories(dynzone_session PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_session
  PUBLIC dynzone_core dynzone_robot dynzone_safety dynzone_perception Eigen3::Eigen
  PRIVATE dynzone_robot_bullet nlohmann_json::nlohmann_json Threads::Threads dynzone_warnings)
