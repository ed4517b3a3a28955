#pragma once
// What liblcm hands a subscription handler, checked before anyone reads it, and what the kernel
// dropped before liblcm saw it. Every lcm_recv_buf_t consumer of dynzone (the skeleton subscriber,
// the bus recorder, calibration's live feed) goes through lcm_message_bytes().
//
// Why. liblcm 1.3.1 (lcm_udpm.c, _recv_short_message) finds a short message's channel name with
// strlen() and computes the data size as datagram size − 8-byte header − name − 1 in uint32
// arithmetic. A datagram whose channel name has no terminating NUL (`LC02` + seqno + name, nothing
// more) makes that wrap: the handler is given data_size 4294967295 (or a little less) and a data
// pointer just past the datagram. Reading that span is a crash. No message liblcm assembles can be
// longer than LCM_MAX_MESSAGE_SIZE (2^28 bytes, lcm.h; fragmented messages are refused above it),
// so a larger size is a malformed datagram: the handler counts it and reads nothing.
//
// Losses. liblcm 1.3.1 keeps its own counters (udp_rx, udp_discarded_bad) private and drops
// messages silently when a subscription's queue (30 messages by default) is full; neither can be
// read through its API. What can be measured is the kernel's count of datagrams dropped because a
// socket's receive buffer was full — the loss seen at high rates (e.g. 20 kHz floods) — from
// /proc/net/udp for this process's sockets bound to the bus's port.
//
// Thread contract: both functions are reentrant; udp_receive_drops() reads /proc (a few hundred
// microseconds), so call it for statistics, not per message.

#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace dynzone::perception {

/// LCM_MAX_MESSAGE_SIZE of liblcm's lcm.h: the largest message liblcm delivers [bytes].
inline constexpr std::uint32_t kLcmMaxMessageBytes = 1u << 28;

/// The message bytes of a received buffer (rbuf->data, rbuf->data_size), or nullopt when the size
/// is impossible (> kLcmMaxMessageBytes, liblcm's wrapped size of a malformed datagram) or the
/// pointer is null with a non-zero size.
[[nodiscard]] std::optional<std::span<const std::uint8_t>> lcm_message_bytes(const void* data, std::uint32_t data_size);

/// The UDP port an LCM URL receives on: udpm://GROUP:PORT?… → PORT (7667 when the URL gives
/// none); the empty URL means $LCM_DEFAULT_URL, else LCM's default udpm://239.255.76.67:7667.
/// nullopt for other providers (file://, memq://), which have no socket.
[[nodiscard]] std::optional<int> lcm_udpm_port(const std::string& lcm_url);

/// Datagrams the kernel dropped for this process's UDP sockets bound to `port` (IPv4 and IPv6)
/// because their receive buffers were full, summed over those sockets; nullopt when it cannot be
/// read (no /proc/net/udp, no such socket).
[[nodiscard]] std::optional<std::int64_t> udp_receive_drops(int port);

}  // namespace dynzone::perception
