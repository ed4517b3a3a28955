find_package(nlohmann_json 3 REQUIRED)

# dynzone_sim: the simulation of the paper's §4: the simulated human, simulations (a session with
# it), adversarial encounters, campaigns in worker processes, gnuplot figures.
add_library(dynzone_sim
  simulated_human.cpp
  simulation.cpp
  campaign.cpp
  plots.cpp
  encounter.cpp
)
target_include_directories(dynzone_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_sim
  PUBLIC dynzone_robot dynzone_safety dynzone_perception dynzone_session Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json dynzone_warnings)
