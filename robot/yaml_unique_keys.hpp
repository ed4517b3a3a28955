#pragma once
// Private helper of the YAML readers (robot parameters, scenarios, calibration and camera_info
// files; each target links yaml-cpp itself): yaml-cpp keeps every entry of a mapping but looks a
// key up by its first occurrence, so `radius_m: 0.1` followed by `radius_m: 1e-12` silently reads
// 0.1 and a hand edit at the end of a file is ignored. Our readers refuse a repeated key instead.
// Header-only so that it adds no yaml-cpp edge to a public interface.

#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>
#include <string>

namespace dynzone::robot::detail {

/// Throws std::runtime_error "SOURCE: duplicate key 'a.b' (line N)" for the first key that occurs
/// twice in one mapping anywhere in `node`. `path` is the key path of `node` ("" at the top).
inline void reject_duplicate_keys(const YAML::Node& node, const std::string& source, const std::string& path = "") {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : YAML::Dump(kv.first);
      const std::string name = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second)
        throw std::runtime_error(source + ": duplicate key '" + name + "' (line " + std::to_string(kv.first.Mark().line + 1) +
                                 "); each key may appear once");
      reject_duplicate_keys(kv.second, source, name);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) reject_duplicate_keys(node[i], source, path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace dynzone::robot::detail
