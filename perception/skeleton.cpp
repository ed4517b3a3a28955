#include "perception/skeleton.hpp"

namespace dynzone::perception {

std::string_view coco18_name(int keypoint) {
  static constexpr std::array<std::string_view, kNumCoco18> kNames = {"Nose",   "Neck",   "RShoulder", "RElbow", "RWrist", "LShoulder",
                                                                      "LElbow", "LWrist", "RHip",      "RKnee",  "RAnkle", "LHip",
                                                                      "LKnee",  "LAnkle", "REye",      "LEye",   "REar",   "LEar"};
  if (keypoint < 0 || keypoint >= kNumCoco18) return "invalid";
  return kNames[static_cast<std::size_t>(keypoint)];
}

}  // namespace dynzone::perception
