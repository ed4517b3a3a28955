#include "calibration/detail/yaml_strict.hpp"

#include "robot/yaml_unique_keys.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dynzone::calibration::detail {
namespace {

std::string where(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return "";
  return " (line " + std::to_string(mark.line + 1) + ")";
}

}  // namespace

std::string read_text_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("cannot read " + what + " '" + path.string() + "': not a regular file");
  if (const std::uintmax_t bytes = std::filesystem::file_size(path, ec); !ec && bytes > kMaxTextFileBytes)
    throw std::runtime_error("cannot read " + what + " '" + path.string() + "': " + std::to_string(bytes) + " bytes, more than " +
                             std::to_string(kMaxTextFileBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + what + " '" + path.string() + "' (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text_file(const std::filesystem::path& path, const std::string& text, const std::string& what) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + what + " '" + path.string() + "'");
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                             ": YAML syntax error: " + e.msg);
  }
  robot::detail::reject_duplicate_keys(root, source);
  return root;
}

StrictMap::StrictMap(const YAML::Node& node, std::string source, std::string prefix)
    : node_(node), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (!node_.IsMap()) {
    const std::string what = prefix_.empty() ? "the document" : prefix_.substr(0, prefix_.size() - 1);
    throw std::runtime_error(source_ + ": " + what + " must be a map of keys" + where(node_));
  }
}

YAML::Node StrictMap::required(const std::string& key) {
  known_.insert(key);
  const YAML::Node value = node_[key];
  if (!value) throw std::runtime_error(name(key) + ": missing key");
  return value;
}

void StrictMap::allow(const std::string& key) { known_.insert(key); }

void StrictMap::finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (known_.count(key) == 0) throw std::runtime_error(name(key) + ": unknown key" + where(entry.first));
  }
}

double StrictMap::number(const std::string& key) {
  const YAML::Node value = required(key);
  try {
    const double x = value.as<double>();
    if (!std::isfinite(x)) throw YAML::BadConversion(value.Mark());
    return x;
  } catch (const YAML::Exception&) {
    throw std::runtime_error(name(key) + " = '" + YAML::Dump(value) + "' is not a finite number" + where(value));
  }
}

int StrictMap::integer(const std::string& key) {
  const YAML::Node value = required(key);
  try {
    return value.as<int>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(name(key) + " = '" + YAML::Dump(value) + "' is not an integer" + where(value));
  }
}

std::string StrictMap::text(const std::string& key) {
  const YAML::Node value = required(key);
  if (!value.IsScalar()) throw std::runtime_error(name(key) + " must be a text value" + where(value));
  return value.as<std::string>();
}

std::vector<double> StrictMap::numbers(const std::string& key, int count) {
  const YAML::Node value = required(key);
  if (!value.IsSequence()) throw std::runtime_error(name(key) + " must be a list of numbers" + where(value));
  if (count >= 0 && static_cast<int>(value.size()) != count) {
    throw std::runtime_error(name(key) + " has " + std::to_string(value.size()) + " values, expected " + std::to_string(count) +
                             where(value));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    try {
      out.push_back(value[i].as<double>());
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name(key) + "[" + std::to_string(i) + "] = '" + YAML::Dump(value[i]) + "' is not a number" +
                               where(value[i]));
    }
    if (!std::isfinite(out.back())) {
      throw std::runtime_error(name(key) + "[" + std::to_string(i) + "] is not finite" + where(value[i]));
    }
  }
  return out;
}

StrictMap StrictMap::map(const std::string& key) {
  const YAML::Node value = required(key);
  if (!value.IsMap()) throw std::runtime_error(name(key) + " must be a map of keys" + where(value));
  return StrictMap(value, source_, prefix_ + key + ".");
}

}  // namespace dynzone::calibration::detail
