find_package(nlohmann_json 3 REQUIRED)

dynzone_add_test(sim_simulated_human_test SOURCES simulated_human_test.cpp LIBS dynzone_sim)
dynzone_add_test(sim_campaign_test SOURCES campaign_test.cpp LIBS dynzone_sim nlohmann_json::nlohmann_json)
# The campaign tests start the dynzone binary (worker processes, interruptions): build it first.
dynzone_add_test(sim_cli_test SOURCES sim_cli_test.cpp LIBS dynzone_app nlohmann_json::nlohmann_json)
add_dependencies(sim_cli_test dynzone)
dynzone_add_test(sim_replay_golden_test SOURCES replay_golden_test.cpp LIBS dynzone_sim dynzone_perception nlohmann_json::nlohmann_json)
dynzone_add_test(sim_tracker_faults_test SOURCES tracker_faults_test.cpp LIBS dynzone_sim dynzone_perception)
dynzone_add_test(sim_encounter_test SOURCES encounter_test.cpp LIBS dynzone_sim dynzone_perception)
