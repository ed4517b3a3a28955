find_package(nlohmann_json 3 REQUIRED)

# Starts the dynzone binary as the simulated driver and as sessions, real processes on a UDP
# multicast bus of their own; the plant's own thread on memq://.
dynzone_add_test(bridge_test THREADS SOURCES bridge_test.cpp LIBS dynzone_app dynzone_bridge dynzone_lcmtypes PkgConfig::LCM nlohmann_json::nlohmann_json)
add_dependencies(bridge_test dynzone)
