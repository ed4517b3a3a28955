#include "robot/urdf_loader.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "robot/model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dynzone::robot::detail {
namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

UrdfLink convert_link(const urdf::Link& link) {
  UrdfLink out;
  out.name = link.name;
  if (link.inertial) {
    const urdf::Inertial& in = *link.inertial;
    out.has_inertial = true;
    out.mass = in.mass;
    out.X_LinkInertial = to_isometry(in.origin);
    out.I_inertial << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  }
  return out;
}

// Attributes urdfdom reads as numbers. It turns one it cannot read ("nan", "inf", "1e999") into 0
// after printing an error, so they are checked here first.
bool numeric_attribute(std::string_view element, std::string_view attribute) {
  if (element == "mass") return attribute == "value";
  if (element == "inertia") return attribute.size() == 3 && attribute[0] == 'i';
  if (element == "origin") return attribute == "xyz" || attribute == "rpy";
  if (element == "axis") return attribute == "xyz";
  if (element == "limit") return attribute == "lower" || attribute == "upper" || attribute == "effort" || attribute == "velocity";
  return false;
}

bool finite_numbers(std::string_view value) {
  std::size_t p = 0;
  bool any = false;
  while (true) {
    while (p < value.size() && std::isspace(static_cast<unsigned char>(value[p]))) ++p;
    if (p == value.size()) return any;
    std::size_t e = p;
    while (e < value.size() && !std::isspace(static_cast<unsigned char>(value[e]))) ++e;
    const std::string token(value.substr(p, e - p));
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(v)) return false;
    any = true;
    p = e;
  }
}

// A single pass over the XML before urdfdom sees it: TinyXML parses elements recursively, so a
// file nested tens of thousands deep overflows the stack. Counts element depth (skipping
// comments, CDATA, declarations and quoted attribute values) and checks the numeric attributes.
void prescan_urdf(std::string_view xml, const std::string& source) {
  int depth = 0, line = 1;
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error("URDF file '" + source + "': line " + std::to_string(line) + ": " + what);
  };
  const auto skip_to = [&](std::size_t& p, std::string_view end) {
    const std::size_t q = xml.find(end, p);
    const std::size_t stop = q == std::string_view::npos ? xml.size() : q + end.size();
    line +=
        static_cast<int>(std::count(xml.begin() + static_cast<std::ptrdiff_t>(p), xml.begin() + static_cast<std::ptrdiff_t>(stop), '\n'));
    p = stop;
  };
  std::size_t p = 0;
  while (p < xml.size()) {
    if (xml[p] != '<') {
      if (xml[p] == '\n') ++line;
      ++p;
      continue;
    }
    const std::string_view rest = xml.substr(p);
    if (rest.starts_with("<!--")) {
      skip_to(p, "-->");
      continue;
    }
    if (rest.starts_with("<![CDATA[")) {
      skip_to(p, "]]>");
      continue;
    }
    if (rest.starts_with("<?")) {
      skip_to(p, "?>");
      continue;
    }
    if (rest.starts_with("<!")) {
      skip_to(p, ">");
      continue;
    }
    if (rest.starts_with("</")) {
      --depth;
      skip_to(p, ">");
      continue;
    }
    ++p;
    std::size_t name_end = p;
    while (name_end < xml.size() && !std::isspace(static_cast<unsigned char>(xml[name_end])) && xml[name_end] != '>' &&
           xml[name_end] != '/')
      ++name_end;
    const std::string_view element = xml.substr(p, name_end - p);
    p = name_end;
    bool self_closing = false;
    while (p < xml.size() && xml[p] != '>') {
      const char c = xml[p];
      if (c == '\n') ++line;
      if (c == '/' && p + 1 < xml.size() && xml[p + 1] == '>') self_closing = true;
      if (c == '=') {
        std::size_t a_end = p;
        while (a_end > name_end && std::isspace(static_cast<unsigned char>(xml[a_end - 1]))) --a_end;
        std::size_t a_begin = a_end;
        while (a_begin > name_end && !std::isspace(static_cast<unsigned char>(xml[a_begin - 1]))) --a_begin;
        const std::string_view attribute = xml.substr(a_begin, a_end - a_begin);
        std::size_t q = p + 1;
        while (q < xml.size() && std::isspace(static_cast<unsigned char>(xml[q]))) ++q;
        if (q < xml.size() && (xml[q] == '"' || xml[q] == '\'')) {
          const std::size_t close = xml.find(xml[q], q + 1);
          if (close == std::string_view::npos) fail("unterminated attribute value of <" + std::string(element) + ">");
          const std::string_view value = xml.substr(q + 1, close - q - 1);
          if (numeric_attribute(element, attribute) && !finite_numbers(value))
            fail("<" + std::string(element) + " " + std::string(attribute) + "=\"" + std::string(value.substr(0, 80)) +
                 "\"> is not a list of finite numbers");
          line += static_cast<int>(std::count(value.begin(), value.end(), '\n'));
          p = close + 1;
          continue;
        }
      }
      ++p;
    }
    ++p;
    if (!self_closing && ++depth > RobotFileLimits::kUrdfMaxDepth)
      fail("elements nested more than " + std::to_string(RobotFileLimits::kUrdfMaxDepth) + " deep (a robot description needs a few)");
  }
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error("URDF file '" + path + "' does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error("URDF file '" + path + "' is not a regular file");
  if (const auto bytes = std::filesystem::file_size(path); static_cast<double>(bytes) > RobotFileLimits::kFileMaxBytes)
    throw std::runtime_error("URDF file '" + path + "' has " + std::to_string(bytes) + " bytes, more than " +
                             std::to_string(static_cast<long long>(RobotFileLimits::kFileMaxBytes)));
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  if (!file) throw std::runtime_error("URDF file '" + path + "' cannot be read");
  return read_urdf_chain_text(text.str(), path);
}

UrdfChain read_urdf_chain_text(const std::string& text, const std::string& path) {
  prescan_urdf(text, path);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    throw std::runtime_error("URDF file '" + path + "' is malformed: " + e.what());
  }
  if (!model) throw std::runtime_error("URDF file '" + path + "' is malformed (urdfdom could not parse it)");

  UrdfChain chain;
  chain.robot_name = model->getName();
  urdf::LinkConstSharedPtr link = model->getRoot();
  if (!link) throw std::runtime_error("URDF file '" + path + "' has no root link");
  chain.root_link = link->name;
  chain.links.push_back(convert_link(*link));
  while (!link->child_joints.empty()) {
    if (link->child_joints.size() > 1)
      throw std::runtime_error("URDF file '" + path + "': link '" + link->name + "' has " + std::to_string(link->child_joints.size()) +
                               " child joints; a serial chain is expected");
    const urdf::Joint& j = *link->child_joints.front();
    UrdfJoint out;
    out.name = j.name;
    out.type = joint_type_name(j.type);
    out.parent_link = j.parent_link_name;
    out.child_link = j.child_link_name;
    out.X_ParentChild = to_isometry(j.parent_to_joint_origin_transform);
    out.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    if (j.limits) {
      out.has_limits = true;
      out.lower = j.limits->lower;
      out.upper = j.limits->upper;
      out.velocity = j.limits->velocity;
      out.effort = j.limits->effort;
    }
    chain.joints.push_back(out);
    link = model->getLink(j.child_link_name);
    if (!link) throw std::runtime_error("URDF file '" + path + "': joint '" + j.name + "' has no child link");
    chain.links.push_back(convert_link(*link));
  }
  return chain;
}

}  // namespace dynzone::robot::detail
