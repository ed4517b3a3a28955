dynzone_add_test(session_metrics_test SOURCES metrics_test.cpp LIBS dynzone_session dynzone_sim)
# Its recorder runs a writer thread.
dynzone_add_test(session_series_files_test THREADS SOURCES series_files_test.cpp LIBS dynzone_session dynzone_sim)
# The loop itself, driven by simulations (sim/simulation.hpp), and the counting allocator.
dynzone_add_test(session_test SOURCES session_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_allocator.cpp LIBS dynzone_session dynzone_sim dynzone_robot dynzone_robot_bullet)
