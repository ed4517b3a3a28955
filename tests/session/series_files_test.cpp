// The session's series files (session/series_files.hpp). The streamed files of SeriesRecorder against
// the oracle of the files written in one go, byte for byte, on a real session with stops; its
// outline against outline_of(); a disk that cannot keep up (a pipe nobody reads yet) drops and
// counts rows and never blocks the producer; a full disk (/dev/full) is a named error that keeps
// the other file; a folder that cannot be written is an error before anything runs.
#include "session/series_files.hpp"

#include "sim/simulation.hpp"

#include "tests/support/cli.hpp"
#include "tests/support/panda.hpp"
#include "tests/support/table1.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace dynzone::session {
namespace {

using dynzone::test::read_text;
using dynzone::test::TempDir;

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(SeriesRecorder, StreamsTheFilesWrittenInOneGoAndTheirOutline) {
  sim::SimConfig c;
  c.supervisor.approach = safety::Approach::kStaticIso;  // its large zones stop the robot for the walking person
  c.max_time_s = 30.0;
  const SessionResult r = sim::run_simulation(dynzone::test::panda(), dynzone::test::table1(), c);
  ASSERT_GT(r.metrics.r_stops, 0);  // the shaded periods are part of what is compared
  TempDir dir("dynzone_series_recorder");
  std::filesystem::create_directories(dir / "batch");
  std::filesystem::create_directories(dir / "streamed");
  write_time_series_csv(r.series, dir / "batch");
  SeriesRecorder recorder(dir / "streamed", 60.0);  // rings that hold the whole session: nothing is dropped, however slow the writer
  // The session's order: each cycle, then the samples until the next.
  std::size_t next = 0;
  for (const CycleSample& cycle : r.series.cycles) {
    for (; next < r.series.control.size() && r.series.control[next].t_s < cycle.t_s; ++next)
      ASSERT_TRUE(recorder.add_sample(r.series.control[next]));
    ASSERT_TRUE(recorder.add_cycle(cycle));
  }
  for (; next < r.series.control.size(); ++next) ASSERT_TRUE(recorder.add_sample(r.series.control[next]));
  const SeriesOutline streamed = recorder.finish(r.series.t_end_s);
  const SeriesRecorderStats st = recorder.stats();
  EXPECT_EQ(st.cycles_written, static_cast<std::int64_t>(r.series.cycles.size()));
  EXPECT_EQ(st.samples_written, static_cast<std::int64_t>(r.series.control.size()));
  EXPECT_EQ(st.cycles_lost + st.samples_lost, 0);
  EXPECT_EQ(st.error, "");
  for (const char* file : {"/cycles.csv", "/control.csv"})
    EXPECT_EQ(read_text(dir / (std::string("streamed") + file)), read_text(dir / (std::string("batch") + file))) << file;
  const SeriesOutline batch = outline_of(r.series);
  EXPECT_EQ(streamed.t_end_s, batch.t_end_s);
  EXPECT_EQ(streamed.has_heading, batch.has_heading);
  EXPECT_TRUE(streamed.has_heading);  // the simulated human has one
  ASSERT_EQ(streamed.stop_periods.size(), batch.stop_periods.size());
  for (std::size_t i = 0; i < batch.stop_periods.size(); ++i) {
    EXPECT_EQ(streamed.stop_periods[i].begin_s, batch.stop_periods[i].begin_s) << i;
    EXPECT_EQ(streamed.stop_periods[i].end_s, batch.stop_periods[i].end_s) << i;
  }
  // finish() is idempotent.
  EXPECT_EQ(recorder.finish(r.series.t_end_s).stop_periods.size(), batch.stop_periods.size());
}

TEST(SeriesRecorder, ADiskThatCannotKeepUpLosesCountedRowsAndNeverBlocksTheSession) {
  TempDir dir("dynzone_series_slow");
  const std::string fifo = dir / "control.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // opened, not read: the pipe fills
  ASSERT_GE(reader, 0);
  SeriesRecorder recorder(dir.path().string(), 0.1);  // rings of 20 cycles and 100 samples
  ControlSample s;
  constexpr int kSamples = 20000;
  const auto begin = std::chrono::steady_clock::now();
  int accepted = 0;
  for (int k = 0; k < kSamples; ++k) {
    s.t_s = k * 1e-3;
    accepted += recorder.add_sample(s);
  }
  const double producer_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_LT(producer_s, 0.5) << "the producer waited for the disk";
  // Now read the pipe to its end while the recorder finishes.
  std::string text;
  std::thread drain([&] {
    ::fcntl(reader, F_SETFL, 0);  // blocking reads from here
    char buf[65536];
    for (ssize_t n; (n = ::read(reader, buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  });
  recorder.finish(kSamples * 1e-3);
  drain.join();
  ::close(reader);
  const SeriesRecorderStats st = recorder.stats();
  EXPECT_EQ(st.samples_written + st.samples_lost, kSamples);
  EXPECT_EQ(st.samples_written, accepted);
  EXPECT_GT(st.samples_lost, kSamples / 2) << "a 64 kB pipe and a 100-sample ring hold a few hundred rows";
  EXPECT_EQ(lines(text), 1 + st.samples_written);  // the header and every row accepted, whole
}

TEST(SeriesRecorder, AFullDiskIsANamedErrorAndTheOtherFileIsKept) {
  TempDir dir("dynzone_series_full");
  std::filesystem::create_symlink("/dev/full", dir / "control.csv");
  SeriesRecorder recorder(dir.path().string());
  CycleSample c;
  ControlSample s;
  for (int k = 0; k < 5000; ++k) {
    s.t_s = k * 1e-3;
    recorder.add_sample(s);
    if (k % 5 == 0) {
      c.t_s = s.t_s;
      recorder.add_cycle(c);
    }
    if (k % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  recorder.finish(5.0);
  const SeriesRecorderStats st = recorder.stats();
  EXPECT_EQ(st.cycles_written + st.cycles_lost, 1000);
  EXPECT_EQ(lines(read_text(dir / "cycles.csv")), 1 + st.cycles_written);
  EXPECT_GT(st.cycles_written, 0);
  EXPECT_GT(st.samples_lost, 0);
  EXPECT_EQ(st.samples_written + st.samples_lost, 5000);
  EXPECT_NE(st.error.find("cannot write '" + (dir / "control.csv") + "': No space left on device"), std::string::npos) << st.error;
}

TEST(SeriesRecorder, AFolderThatCannotBeWrittenIsAnErrorNamingTheFile) {
  TempDir dir("dynzone_series_nodir");
  try {
    SeriesRecorder recorder(dir / "missing");
    FAIL() << "opened files in a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + (dir / "missing/cycles.csv") + "'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SeriesRecorder(dir.path().string(), 0.0), std::invalid_argument);
  EXPECT_THROW(SeriesRecorder(dir.path().string(), 1e9), std::invalid_argument);
}

}  // namespace
}  // namespace dynzone::session
