dynzone_add_bench(bridge_bench SOURCES bridge_bench.cpp LIBS dynzone_bridge dynzone_robot PkgConfig::LCM)
