#pragma once
// Benchmark support: the shipped Panda model, loaded once.

#include "robot/model.hpp"

#include <string>

namespace dynzone::bench {

inline const robot::Model& panda() {
  static const robot::Model m =
      robot::load_model(std::string(DYNZONE_DATA_DIR) + "/robots/panda.urdf", std::string(DYNZONE_DATA_DIR) + "/robots/panda_params.yaml");
  return m;
}

}  // namespace dynzone::bench
