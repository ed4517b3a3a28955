find_package(nlohmann_json 3 REQUIRED)

# The session runner and the simulation of the paper's §4: human sources (simulated, recorded,
# live), the runner, metrics, campaigns, plots.
add_library(dynzone_sim
  simulated_human.cpp
  metrics.cpp
  series_files.cpp
  sim_runner.cpp
  campaign.cpp
  plots.cpp
  recorded_human.cpp
  live_human.cpp
  encounter.cpp
)
target_include_directories(dynzone_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_sim
  PUBLIC dynzone_robot dynzone_safety dynzone_perception Eigen3::Eigen
  PRIVATE dynzone_robot_bullet nlohmann_json::nlohmann_json dynzone_warnings)
