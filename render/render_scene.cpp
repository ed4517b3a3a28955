#include "render/render_scene.hpp"

namespace dynzone::render {

const char* to_string(SafetyState state) {
  switch (state) {
    case SafetyState::kClear:
      return "CLEAR";
    case SafetyState::kStopping:
      return "STOPPING";
    case SafetyState::kStopped:
      return "STOPPED";
  }
  return "UNKNOWN";
}

}  // namespace dynzone::render
