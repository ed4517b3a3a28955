# FCL runs in the benchmark as the peer to quote ratios against; the library never links it.
find_package(fcl REQUIRED)

dynzone_add_bench(capsule_bench SOURCES capsule_bench.cpp LIBS dynzone_core fcl)
