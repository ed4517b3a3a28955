#pragma once
// Private to dynzone_calibration: strict reading of YAML maps. Every key must be known, every
// required key present, every value of the right type; errors name the source, the key path and
// the offending value.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace dynzone::calibration::detail {

/// Largest calibration or camera_info file read [bytes]; they are a few kilobytes.
inline constexpr std::uintmax_t kMaxTextFileBytes = 1u << 20;

/// The whole file as text; throws std::runtime_error "cannot read WHAT 'PATH'" when it cannot be
/// opened, is not a regular file (a directory, /dev/zero) or is larger than kMaxTextFileBytes.
std::string read_text_file(const std::filesystem::path& path, const std::string& what);

/// Writes text to a file (replacing it); throws naming the file when it cannot be written.
void write_text_file(const std::filesystem::path& path, const std::string& text, const std::string& what);

/// Parses YAML text; a syntax error becomes std::runtime_error "SOURCE:LINE:COLUMN: message", a
/// key repeated in one map "SOURCE: duplicate key 'a.b' (line N)".
YAML::Node parse_yaml(const std::string& text, const std::string& source);

/// A YAML map read key by key. Call finish() after reading to reject keys nobody asked for.
class StrictMap {
 public:
  /// `source` names the file in messages; `prefix` is the key path of this map ("" at the top,
  /// "intrinsics." inside a map), so messages read "calibration.yaml: intrinsics.fx ...".
  StrictMap(const YAML::Node& node, std::string source, std::string prefix = "");

  YAML::Node required(const std::string& key);
  /// Marks `key` as known even if it is absent or not read (keys of other tools we tolerate).
  void allow(const std::string& key);
  /// Throws naming the first key that was neither read nor allowed.
  void finish() const;

  double number(const std::string& key);
  int integer(const std::string& key);
  std::string text(const std::string& key);
  /// A flow or block sequence of exactly `count` numbers (any count when count < 0).
  std::vector<double> numbers(const std::string& key, int count);
  StrictMap map(const std::string& key);

  /// "SOURCE: PREFIXkey", for messages of callers that validate values themselves.
  std::string name(const std::string& key) const { return source_ + ": " + prefix_ + key; }

 private:
  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace dynzone::calibration::detail
