# FCL is a test-only peer oracle for the capsule geometry; the library never links it.
find_package(fcl REQUIRED)

dynzone_add_test(capsule_test SOURCES capsule_test.cpp LIBS dynzone_core fcl)
