find_package(nlohmann_json 3 REQUIRED)

dynzone_add_test(app_cli_test SOURCES cli_test.cpp LIBS dynzone_app)
dynzone_add_test(app_scenario_test SOURCES scenario_test.cpp LIBS dynzone_app)
# Its session renders the overlay video live: OSMesa's own leaks are suppressed.
dynzone_add_test(app_session_observer_test SOURCES session_observer_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_allocator.cpp
                 ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp LIBS dynzone_app)
# Starts the dynzone binary, lcm-logger and lcm-logplayer (liblcm-bin) as real processes.
dynzone_add_test(app_replay_cli_test THREADS SOURCES replay_cli_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/osmesa_lsan_suppressions.cpp LIBS dynzone_app dynzone_calibration dynzone_perception dynzone_lcmtypes PkgConfig::LCM nlohmann_json::nlohmann_json)
add_dependencies(app_replay_cli_test dynzone)
