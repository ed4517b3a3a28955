# dynzone_core: the shared vocabulary — capsules and their geometry, the human input of the
# supervisor. Eigen only, so that perception, the renderer and telemetry can speak of capsules and
# people without linking the safety library (and Ipopt behind it).
add_library(dynzone_core
  capsule.cpp
  human_input.cpp
)
target_include_directories(dynzone_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dynzone_core PUBLIC Eigen3::Eigen PRIVATE dynzone_warnings)
