#include "perception/lcm_datagram.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

namespace dynzone::perception {

std::optional<std::span<const std::uint8_t>> lcm_message_bytes(const void* data, std::uint32_t data_size) {
  if (data_size > kLcmMaxMessageBytes) return std::nullopt;
  if (data == nullptr && data_size != 0) return std::nullopt;
  return std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data), data_size);
}

std::optional<int> lcm_udpm_port(const std::string& lcm_url) {
  std::string url = lcm_url;
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    url = env != nullptr && *env != '\0' ? env : "udpm://239.255.76.67:7667";
  }
  constexpr std::string_view kScheme = "udpm://";
  if (url.rfind(kScheme, 0) != 0) return std::nullopt;
  const std::string address = url.substr(kScheme.size(), url.find('?') - kScheme.size());
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos) return 7667;
  try {
    std::size_t used = 0;
    const int port = std::stoi(address.substr(colon + 1), &used);
    if (used != address.size() - colon - 1 || port <= 0 || port > 65535) return std::nullopt;
    return port;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::optional<std::int64_t> udp_receive_drops(int port) {
  std::set<unsigned long> own_sockets;
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
    std::error_code link_ec;
    const std::string target = std::filesystem::read_symlink(fd.path(), link_ec).string();
    if (!link_ec && target.rfind("socket:[", 0) == 0) own_sockets.insert(std::strtoul(target.c_str() + 8, nullptr, 10));
  }
  if (ec) return std::nullopt;
  bool found = false;
  std::int64_t drops = 0;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // column titles
    while (std::getline(in, line)) {
      // sl local_address rem_address st tx:rx tr:when retrnsmt uid timeout inode ref pointer drops
      std::istringstream row(line);
      std::vector<std::string> f;
      for (std::string field; row >> field;) f.push_back(field);
      if (f.size() < 13) continue;
      const std::size_t colon = f[1].rfind(':');
      if (colon == std::string::npos || std::strtol(f[1].c_str() + colon + 1, nullptr, 16) != port) continue;
      if (own_sockets.count(std::strtoul(f[9].c_str(), nullptr, 10)) == 0) continue;
      found = true;
      drops += std::strtoll(f[12].c_str(), nullptr, 10);
    }
  }
  if (!found) return std::nullopt;
  return drops;
}

}  // namespace dynzone::perception
