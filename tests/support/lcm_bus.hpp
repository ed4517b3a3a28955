#pragma once
// A multicast LCM bus of its own for a test (ctest runs tests in parallel), on loopback with
// ttl=0; empty when multicast on loopback does not work on this machine (the caller skips).

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>

namespace dynzone::test {

inline std::string multicast_url(int port) {
  const std::string url = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
  lcm::LCM bus(url);
  if (!bus.good()) return "";
  bool received = false;
  struct Flag {  // liblcm's C API: the C++ wrapper's subscriptions fail UBSan's vptr check (LCM 1.3.1)
    static void on(const lcm_recv_buf_t*, const char*, void* f) { *static_cast<bool*>(f) = true; }
  };
  lcm_subscribe(bus.getUnderlyingLCM(), "PROBE", &Flag::on, &received);
  const std::uint8_t byte = 1;
  for (int i = 0; i < 5 && !received; ++i) {
    bus.publish("PROBE", &byte, 1);
    bus.handleTimeout(100);
  }
  return received ? url : "";
}

}  // namespace dynzone::test
