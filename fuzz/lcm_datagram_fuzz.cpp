// Fuzzes what our LCM handlers do with a raw datagram as liblcm 1.3.1 delivers it. The input is
// one UDP datagram; this reproduces lcm_udpm.c's _recv_short_message on it (the receive buffer
// holds stale bytes of an earlier packet past the datagram, the channel is found with strlen(),
// data_size = datagram size - 8 - channel length - 1 in uint32 arithmetic, so a channel without
// its NUL wraps it to ~4294967295) and then runs the handlers' path: lcm_message_bytes(), the
// skeleton decoder and checks (the subscriber), and a log event (the recorder). Oracle: no
// crash, no read outside the datagram (ASan), and a size liblcm wrapped is always refused.
#include "perception/event_log.hpp"
#include "perception/lcm_datagram.hpp"
#include "perception/skeleton_check.hpp"
#include "perception/skeleton_lcm.hpp"

#include <cstdlib>
#include <cstring>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dynzone::perception;
  constexpr std::size_t kHeader = 8, kMaxDatagram = 65536, kMaxChannel = 63;
  if (size < kHeader || size > kMaxDatagram - 1) return 0;
  if (std::memcmp(data, "LC02", 4) != 0) return 0;  // liblcm's long (fragmented) messages are not handed over per datagram
  // liblcm's receive buffer: 65536 + 1 bytes, byte 65536 zeroed, stale bytes past the datagram.
  static std::vector<std::uint8_t> buffer(kMaxDatagram + 1);
  std::memcpy(buffer.data(), data, size);
  std::memset(buffer.data() + size, 'X', 16);  // a stale channel tail...
  buffer[size + 16] = 0;                       // ...ending in an old NUL
  buffer[kMaxDatagram] = 0;
  const char* channel = reinterpret_cast<const char*>(buffer.data() + kHeader);
  const std::size_t channel_size = std::strlen(channel);
  if (channel_size > kMaxChannel) return 0;  // liblcm: udp_discarded_bad
  const std::uint32_t data_offset = static_cast<std::uint32_t>(kHeader + channel_size + 1);
  const std::uint32_t data_size = static_cast<std::uint32_t>(size) - data_offset;  // wraps as in liblcm

  const auto bytes = lcm_message_bytes(buffer.data() + data_offset, data_size);
  if (data_offset > size) {
    if (bytes) std::abort();  // a wrapped size must never be read
    return 0;
  }
  if (!bytes) std::abort();
  // Only the datagram itself is handed to the decoders, so ASan sees any read past it.
  const std::vector<std::uint8_t> message(bytes->begin(), bytes->end());
  SkeletonList list;
  if (decode_skeleton_list(message, list).ok) (void)check_skeletons(list, SkeletonLimits{});
  if (channel_size > 0) {
    std::vector<std::uint8_t> log;
    append_log_event(log, 0, 0, std::string_view(channel, channel_size), message);
    LogReader reader(log);
    const auto e = reader.next();
    if (!e || e->data.size() != message.size()) std::abort();
  }
  return 0;
}
