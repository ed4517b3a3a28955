find_package(GTest REQUIRED)
include(GoogleTest)

# dynzone_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable registered with ctest.
# Tests find shipped data through DYNZONE_DATA_DIR and third-party data through
# DYNZONE_THIRD_PARTY_DIR (compile definitions), never through the working directory.
function(dynzone_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main dynzone_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DYNZONE_DATA_DIR="${DYNZONE_DATA_DIR}"
                                             DYNZONE_THIRD_PARTY_DIR="${DYNZONE_THIRD_PARTY_DIR}"
                                             DYNZONE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(robot)
add_subdirectory(calibration)
add_subdirectory(safety)
add_subdirectory(perception)
add_subdirectory(lcmtypes)
add_subdirectory(app)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(telemetry)
