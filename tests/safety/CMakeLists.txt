# FCL is a test-only peer oracle for the capsule geometry; the library never links it.
find_package(fcl REQUIRED)

dynzone_add_test(geometry_test SOURCES geometry_test.cpp LIBS dynzone_safety fcl)
dynzone_add_test(task_generator_test SOURCES task_generator_test.cpp LIBS dynzone_safety)
dynzone_add_test(stop_time_test SOURCES stop_time_test.cpp LIBS dynzone_safety)
dynzone_add_test(supervisor_test SOURCES supervisor_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_allocator.cpp LIBS dynzone_safety)
dynzone_add_test(separation_test SOURCES separation_test.cpp LIBS dynzone_safety)
dynzone_add_test(ipopt_stop_time_test SOURCES ipopt_stop_time_test.cpp LIBS dynzone_safety)
