// perception/lcm_datagram.hpp: the size check every lcm_recv_buf_t consumer makes, and the
// malformed datagram of issue #15 (`LC02` + seqno + a channel name without its NUL, which liblcm
// 1.3.1 delivers with data_size 4294967295) sent from a raw UDP socket among good messages:
//  - to the skeleton subscriber in this process: counted as a decode error, the good ones used;
//  - to `dynzone record` as a real process: it survives, records every good message, and
//    record_bus() (in-process) counts the bad datagrams;
//  - `record --channels '('`: an error naming the expression, exit 1.
// Each test has a multicast bus of its own (ctest runs tests in parallel); all are skipped, with
// the reason, where the host has no multicast on loopback.
#include "perception/bus_recorder.hpp"
#include "perception/event_log.hpp"
#include "perception/lcm_datagram.hpp"
#include "perception/skeleton_lcm.hpp"
#include "perception/skeleton_subscriber.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/lcm_bus.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <regex>
#include <thread>

namespace dynzone::perception {
namespace {

using test::read_text;
using test::TempDir;

using test::multicast_url;

/// A raw UDP sender to the LCM multicast group on `port` (ttl 0: this host only).
class RawSender {
 public:
  explicit RawSender(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    const unsigned char ttl = 0, loop = 1;
    ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
    std::memset(&to_, 0, sizeof to_);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "239.255.76.67", &to_.sin_addr);
  }
  ~RawSender() { ::close(fd_); }

  /// A short LCM message: magic "LC02", sequence number, channel, NUL (when `terminate`), data.
  void send(std::uint32_t seqno, const std::string& channel, const std::vector<std::uint8_t>& data, bool terminate) {
    std::vector<std::uint8_t> d = {'L', 'C', '0', '2'};
    for (int i = 3; i >= 0; --i) d.push_back(static_cast<std::uint8_t>(seqno >> (8 * i)));
    d.insert(d.end(), channel.begin(), channel.end());
    if (terminate) d.push_back(0);
    d.insert(d.end(), data.begin(), data.end());
    ::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

std::vector<std::uint8_t> good_message(int i) {
  SkeletonList l;
  l.utime_us = l.capture_utime_us = 1'700'000'000'000'000 + i * 33'333;
  l.frame_id = "panda_link0";
  Skeleton body;
  for (int k = 0; k < kNumCoco18; ++k) {
    body.p_m[k] = Eigen::Vector3d(2.0, 0.0, 1.0 + 0.03 * k);
    body.confidence[k] = 1.0;
  }
  l.bodies.push_back(body);
  return encode_skeleton_list(l);
}

/// 20 good skeleton lists, each followed by 5 malformed datagrams (the channel without its NUL).
void send_mixed_traffic(int port) {
  RawSender sender(port);
  std::uint32_t seqno = 0;
  for (int i = 0; i < 20; ++i) {
    sender.send(seqno++, "HUMAN_SKELETONS", good_message(i), true);
    for (int k = 0; k < 5; ++k) sender.send(seqno++, "HUMAN_SKELETONS", {}, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(LcmDatagram, ImpossibleSizesAreRefused) {
  const std::uint8_t byte = 7;
  EXPECT_EQ(lcm_message_bytes(&byte, 1)->size(), 1u);
  EXPECT_EQ(lcm_message_bytes(&byte, kLcmMaxMessageBytes)->size(), kLcmMaxMessageBytes);  // never read here
  EXPECT_FALSE(lcm_message_bytes(&byte, kLcmMaxMessageBytes + 1));
  EXPECT_FALSE(lcm_message_bytes(&byte, 4294967295u));  // liblcm 1.3.1's wrapped size
  EXPECT_FALSE(lcm_message_bytes(nullptr, 3));
  EXPECT_EQ(lcm_message_bytes(nullptr, 0)->size(), 0u);
}

TEST(LcmDatagram, UdpmPorts) {
  EXPECT_EQ(lcm_udpm_port("udpm://239.255.76.67:7681?ttl=0"), 7681);
  EXPECT_EQ(lcm_udpm_port("udpm://239.255.76.67"), 7667);
  EXPECT_FALSE(lcm_udpm_port("file:///tmp/x.lcmlog?speed=1"));
  EXPECT_FALSE(lcm_udpm_port("udpm://239.255.76.67:0x1f"));
  EXPECT_FALSE(lcm_udpm_port("udpm://239.255.76.67:99999"));
}

TEST(LcmDatagram, TheSubscriberCountsMalformedDatagramsAndUsesTheGoodOnes) {
  const std::string url = multicast_url(7691);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host";
  SkeletonSubscriber subscriber(url, "HUMAN_SKELETONS", SkeletonLimits{});
  send_mixed_traffic(7691);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const SubscriberStats st = subscriber.stats();
  EXPECT_EQ(st.accepted, 20) << st.first_problem;
  EXPECT_GE(st.decode_errors, 1) << "no malformed datagram reached the handler";
  EXPECT_EQ(st.received, st.accepted + st.decode_errors);
  EXPECT_NE(st.first_problem.find("impossible size of 4294967295 bytes"), std::string::npos) << st.first_problem;
  EXPECT_GE(st.receive_drops, 0) << "the kernel's drop count of the bus's socket is readable on Linux";
}

TEST(LcmDatagram, RecordBusCountsMalformedDatagramsAndRecordsTheGoodOnes) {
  const std::string url = multicast_url(7692);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host";
  TempDir dir("dynzone_lcm_datagram");
  RecorderParams params;
  params.lcm_url = url;
  params.channels = "HUMAN_SKELETONS";
  std::atomic<bool> subscribed{false}, stop{false};
  params.on_subscribed = [&subscribed] { subscribed = true; };
  RecorderStats st;
  std::thread recorder([&] { st = record_bus(params, dir / "rec.lcmlog", stop); });
  while (!subscribed) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  send_mixed_traffic(7692);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  recorder.join();
  EXPECT_EQ(st.events, 20);
  EXPECT_GE(st.bad_datagrams, 1) << "no malformed datagram reached the handler";
  EXPECT_NE(st.first_problem.find("impossible size"), std::string::npos) << st.first_problem;
  EXPECT_GE(st.receive_drops, 0);
  const std::vector<std::uint8_t> bytes = read_file_bytes(dir / "rec.lcmlog");
  LogReader reader(bytes);
  int n = 0;
  while (const auto e = reader.next()) EXPECT_EQ(std::vector<std::uint8_t>(e->data.begin(), e->data.end()), good_message(n++));
  EXPECT_EQ(n, 20);
  EXPECT_TRUE(reader.stats().clean()) << reader.stats().first_problem;
}

TEST(LcmDatagram, TheRecordCommandSurvivesMalformedDatagrams) {
  const std::string url = multicast_url(7693);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host";
  TempDir dir("dynzone_lcm_datagram_cli");
  const pid_t recorder = test::spawn_process({test::dynzone_binary(), "record", "--out", dir / "rec.lcmlog", "--lcm-url", url},
                                             dir / "rec.out", dir / "rec.err");
  ASSERT_GT(recorder, 0);
  ASSERT_TRUE(test::wait_for_text(dir / "rec.out", "recording")) << read_text(dir / "rec.err");
  send_mixed_traffic(7693);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(recorder, SIGINT);
  EXPECT_EQ(test::wait_process(recorder), 0) << read_text(dir / "rec.err");  // no SIGSEGV (139)
  EXPECT_NE(read_text(dir / "rec.out").find("recorded 20 events"), std::string::npos) << read_text(dir / "rec.out");
  const std::vector<std::uint8_t> bytes = read_file_bytes(dir / "rec.lcmlog");
  LogReader reader(bytes);
  int n = 0;
  while (reader.next()) ++n;
  EXPECT_EQ(n, 20);
}

TEST(LcmDatagram, TheLiveCommandSurvivesMalformedDatagrams) {
  const std::string url = multicast_url(7695);
  if (url.empty()) GTEST_SKIP() << "no UDP multicast on loopback on this host";
  TempDir dir("dynzone_lcm_datagram_live");
  const pid_t live = test::spawn_process(
      {test::dynzone_binary(), "live", "--lcm-url", url, "--telemetry", "off", "--duration", "2.5", "--out", dir / "out", "--no-plots"},
      dir / "live.out", dir / "live.err");
  ASSERT_GT(live, 0);
  ASSERT_TRUE(test::wait_for_text(dir / "live.out", "Ctrl-C ends")) << read_text(dir / "live.err");
  send_mixed_traffic(7695);
  EXPECT_EQ(test::wait_process(live), 0) << read_text(dir / "live.err");  // no SIGSEGV (139)
  const std::string out = read_text(dir / "live.out");
  const std::regex counts("skeletons: (\\d+) received, (\\d+) used, (\\d+) did not decode");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, counts)) << out;
  EXPECT_GE(std::stoi(m[1]), 21) << out;  // the 20 good lists and at least one malformed datagram
  EXPECT_GE(std::stoi(m[3]), 1) << out;
  EXPECT_NE(out.find("impossible size of 4294967295 bytes"), std::string::npos) << out;
}

TEST(LcmDatagram, ABadChannelExpressionIsAnErrorNamingIt) {
  RecorderParams params;
  params.channels = "(";
  try {
    params.validate();
    FAIL() << "'(' accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channels = '('"), std::string::npos) << e.what();
  }
  params.channels = "HUMAN_SKELETONS|PANDA_STATUS|(?i)panda_.*";
  EXPECT_NO_THROW(params.validate());
  TempDir dir("dynzone_lcm_datagram_regex");
  const test::CliResult r =
      test::run_cli({"record", "--channels", "(", "--out", dir / "x.lcmlog", "--lcm-url", "udpm://239.255.76.67:7694?ttl=0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dynzone: error: recorder: channels = '('"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dynzone::perception
