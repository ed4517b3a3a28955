find_package(nlohmann_json 3 REQUIRED)

# Start the dynzone binary as the simulated driver and as sessions, real processes on a UDP
# multicast bus of their own; the plant's own thread on memq://. The long real-time sessions run
# alone (SERIAL): two 1 kHz loops and a driver on a 2-core machine must not share it.
dynzone_add_test(bridge_test THREADS SOURCES bridge_test.cpp LIBS dynzone_app dynzone_bridge dynzone_lcmtypes PkgConfig::LCM nlohmann_json::nlohmann_json)
add_dependencies(bridge_test dynzone)
dynzone_add_test(bridge_session_test THREADS SERIAL SOURCES bridge_session_test.cpp LIBS dynzone_app dynzone_bridge dynzone_lcmtypes PkgConfig::LCM nlohmann_json::nlohmann_json)
add_dependencies(bridge_session_test dynzone)
