// LCM event logs (perception/event_log.hpp): the byte layout of LCM's log file format ([lcm]), both
// directions against liblcm's own lcm::LogFile and against the real lcm-logger and
// lcm-logplayer programs (Debian liblcm-bin), and every kind of corruption.
#include "perception/event_log.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace dynzone::perception {
namespace {

namespace fs = std::filesystem;

struct Event {
  std::int64_t timestamp_us;
  std::string channel;
  std::vector<std::uint8_t> data;
  bool operator==(const Event&) const = default;
};

std::vector<Event> read_all(std::span<const std::uint8_t> log, LogReadStats* stats = nullptr) {
  LogReader r(log);
  std::vector<Event> out;
  while (const auto e = r.next()) out.push_back({e->timestamp_us, std::string(e->channel), {e->data.begin(), e->data.end()}});
  if (stats != nullptr) *stats = r.stats();
  return out;
}

std::vector<Event> sample_events(int n) {
  std::vector<Event> events;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(40 + (i * 37) % 700));
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<std::uint8_t>(i * 31 + static_cast<int>(k));
    events.push_back({1'700'000'000'000'000 + i * 33'333, i % 3 == 0 ? "ROBOT_STATE" : "HUMAN_SKELETONS", data});
  }
  return events;
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("dynzone_log_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

void write_log(const std::string& path, const std::vector<Event>& events) {
  LogWriter w(path);
  for (const Event& e : events) w.write(e.timestamp_us, e.channel, e.data);
  w.close();
}

TEST(EventLog, ByteLayoutIsTheLcmFormat) {
  std::vector<std::uint8_t> out;
  const std::vector<std::uint8_t> data = {0xDE, 0xAD};
  append_log_event(out, 3, 0x0102030405060708, "AB", data);
  const std::vector<std::uint8_t> expected = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0, 0, 3, 1,   2,   3,    4,
                                              5,    6,    7,    8,    0, 0, 0, 2, 0, 0, 0, 2, 'A', 'B', 0xDE, 0xAD};
  EXPECT_EQ(out, expected);
  LogReadStats st;
  const std::vector<Event> back = read_all(out, &st);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0], (Event{0x0102030405060708, "AB", data}));
  EXPECT_TRUE(st.clean());
}

TEST(EventLog, LiblcmReadsOursAndWeReadLiblcms) {
  TempDir dir;
  const std::vector<Event> events = sample_events(50);
  write_log(dir / "ours.log", events);
  {
    lcm::LogFile in(dir / "ours.log", "r");
    ASSERT_TRUE(in.good());
    lcm::LogFile out(dir / "theirs.log", "w");
    for (std::size_t i = 0; i < events.size(); ++i) {
      const lcm::LogEvent* e = in.readNextEvent();
      ASSERT_NE(e, nullptr) << i;
      EXPECT_EQ(e->eventnum, static_cast<std::int64_t>(i));
      EXPECT_EQ(e->timestamp, events[i].timestamp_us);
      EXPECT_EQ(e->channel, events[i].channel);
      ASSERT_EQ(static_cast<std::size_t>(e->datalen), events[i].data.size());
      EXPECT_EQ(std::memcmp(e->data, events[i].data.data(), events[i].data.size()), 0);
      lcm::LogEvent copy = *e;
      out.writeEvent(&copy);
    }
    EXPECT_EQ(in.readNextEvent(), nullptr);
  }
  const std::vector<std::uint8_t> theirs = read_file_bytes(dir / "theirs.log");
  LogReadStats st;
  EXPECT_EQ(read_all(theirs, &st), events);
  EXPECT_TRUE(st.clean());
  EXPECT_EQ(theirs, read_file_bytes(dir / "ours.log"));  // byte for byte the same file
}

// Same channels and payloads in the same order; the tools stamp their own receipt times.
void expect_same_messages(const std::vector<Event>& got, const std::vector<Event>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, expected[i].channel) << i;
    EXPECT_EQ(got[i].data, expected[i].data) << i;
  }
}

TEST(EventLog, LcmLogplayerPlaysWhatWeWrite) {
  // lcm-logplayer reads our log and publishes every event into LCM's file provider in write
  // mode, i.e. LCM's own log writer; we read that file back.
  TempDir dir;
  const std::vector<Event> events = sample_events(120);
  write_log(dir / "ours.log", events);
  const std::string cmd =
      std::string(LCM_LOGPLAYER) + " -s 1000 -l 'file://" + (dir / "played.log") + "?mode=w' '" + (dir / "ours.log") + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  LogReadStats st;
  expect_same_messages(read_all(read_file_bytes(dir / "played.log"), &st), events);
  EXPECT_TRUE(st.clean());
}

TEST(EventLog, WeReadWhatLcmLoggerRecords) {
  // lcm-logger records from LCM's file provider reading our log (the bus is the log, no network).
  // It exits as soon as the provider reports the end and can lose the event it received last
  // (seen 1 run in 3 at speed 10), so a sentinel on another channel goes last.
  TempDir dir;
  std::vector<Event> events = sample_events(120);
  write_log(dir / "source.log", [&] {
    std::vector<Event> with_sentinel = events;
    with_sentinel.push_back({events.back().timestamp_us + 500'000, "SENTINEL", {1, 2, 3}});
    return with_sentinel;
  }());
  const std::string cmd = std::string(LCM_LOGGER) + " -q -f --lcm-url='file://" + (dir / "source.log") + "?speed=50' '" +
                          (dir / "recorded.log") + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  LogReadStats st;
  std::vector<Event> got = read_all(read_file_bytes(dir / "recorded.log"), &st);
  EXPECT_TRUE(st.clean()) << st.first_problem;
  if (!got.empty() && got.back().channel == "SENTINEL") got.pop_back();
  expect_same_messages(got, events);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i].timestamp_us, got[i - 1].timestamp_us);
}

std::vector<std::uint8_t> three_events() {
  std::vector<std::uint8_t> log;
  const std::vector<std::uint8_t> data(100, 7);
  for (int i = 0; i < 3; ++i) append_log_event(log, i, 1000 * i, "CH", data);
  return log;  // 130 bytes per event
}

TEST(EventLog, BadSyncWordIsSkippedAndCounted) {
  std::vector<std::uint8_t> log = three_events();
  log[130] = 0x00;  // second event's sync word
  LogReadStats st;
  const std::vector<Event> got = read_all(log, &st);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].timestamp_us, 2000);
  EXPECT_EQ(st.resyncs, 1);
  EXPECT_EQ(st.bytes_skipped, 130);
  EXPECT_EQ(st.first_problem, "bad sync word 0x00a1da01 at byte 130");
  // Garbage before the first event.
  std::vector<std::uint8_t> prefixed = {1, 2, 3, 4, 5};
  prefixed.insert(prefixed.end(), log.begin(), log.end());
  EXPECT_EQ(read_all(prefixed, &st).size(), 2u);
  EXPECT_EQ(st.resyncs, 2);
}

TEST(EventLog, TruncatedLastEventEndsTheLog) {
  const std::vector<std::uint8_t> log = three_events();
  for (const std::size_t cut : {260u + 1u, 260u + 27u, 260u + 28u, 260u + 129u}) {
    LogReadStats st;
    EXPECT_EQ(read_all(std::span(log.data(), cut), &st).size(), 2u) << cut;
    EXPECT_TRUE(st.truncated_tail) << cut;
    EXPECT_EQ(st.resyncs, 0) << cut;
    EXPECT_EQ(st.bytes_skipped, static_cast<std::int64_t>(cut - 260)) << cut;
  }
  LogReadStats st;
  (void)read_all(std::span(log.data(), 260u + 40u), &st);
  EXPECT_EQ(st.first_problem, "last event at byte 260 needs 102 bytes after its header, 12 left (truncated log)");
}

TEST(EventLog, LengthsPastTheEndOrImpossibleAreSkipped) {
  std::vector<std::uint8_t> log = three_events();
  log[130 + 24] = 0x7f;  // second event's data length -> about 2 GB, past the end; a third event follows
  LogReadStats st;
  std::vector<Event> got = read_all(log, &st);
  EXPECT_EQ(got.size(), 2u);
  EXPECT_EQ(st.resyncs, 1);
  EXPECT_FALSE(st.truncated_tail);
  EXPECT_EQ(st.first_problem, "event at byte 130 has lengths past the end of the log");
  log = three_events();
  log[130 + 20] = 0;
  log[130 + 23] = 0;  // channel length 0
  got = read_all(log, &st);
  EXPECT_EQ(got.size(), 2u);
  EXPECT_EQ(st.first_problem, "channel length 0 at byte 130 is not in 1..255");
}

TEST(EventLog, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> clean;
  const std::vector<Event> events = sample_events(30);
  for (std::size_t i = 0; i < events.size(); ++i)
    append_log_event(clean, static_cast<std::int64_t>(i), events[i].timestamp_us, events[i].channel, events[i].data);
  std::int64_t returned = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> log = clean;
    for (int f = 0; f < 1 + trial % 8; ++f) log[rng() % log.size()] = static_cast<std::uint8_t>(rng());
    log.resize(log.size() - rng() % 200);
    LogReadStats st;
    for (const Event& e : read_all(log, &st)) {
      EXPECT_GE(e.channel.size(), 1u);
      ++returned;
    }
  }
  EXPECT_GT(returned, 3000 * 20);  // most events survive a few flipped bytes
}

TEST(EventLog, WriterErrorsNameThePath) {
  EXPECT_THROW(
      {
        try {
          LogWriter w("/nonexistent/dir/x.log");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.log: cannot create log"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
  TempDir dir;
  LogWriter w(dir / "x.log");
  EXPECT_THROW(w.write(0, "", {}), std::invalid_argument);
  EXPECT_THROW(w.write(0, std::string(256, 'c'), {}), std::invalid_argument);
  EXPECT_THROW((void)read_file_bytes(dir / "missing.log"), std::runtime_error);
}

}  // namespace
}  // namespace dynzone::perception
