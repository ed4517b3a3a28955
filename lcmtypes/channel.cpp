#include "lcmtypes/channel.hpp"

#include <cstddef>

namespace dynzone::lcmtypes {

namespace {
constexpr std::size_t kMaxChannelChars = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH of lcm/lcm.h

bool allowed(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '/';
}
}  // namespace

std::string literal_channel_problem(std::string_view name) {
  const std::string quoted = "channel '" + std::string(name) + "'";
  if (name.empty()) return quoted + " is empty";
  if (name.size() > kMaxChannelChars)
    return quoted + " has " + std::to_string(name.size()) + " characters; LCM takes at most " + std::to_string(kMaxChannelChars);
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (allowed(name[i])) continue;
    const unsigned char c = static_cast<unsigned char>(name[i]);
    const std::string shown = c >= 0x20 && c < 0x7f ? "'" + std::string(1, name[i]) + "'" : "byte " + std::to_string(c);
    return quoted + " is not a literal channel name: " + shown + " at position " + std::to_string(i + 1) +
           " (letters, digits, '_', '-' and '/' only; liblcm would read it as a regular expression)";
  }
  return "";
}

}  // namespace dynzone::lcmtypes
