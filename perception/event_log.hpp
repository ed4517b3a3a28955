#pragma once

// Reader and writer of LCM event logs, the file format of lcm-logger and lcm-logplayer
// ([lcm] log-file-format.md, docs/references.md): a sequence of events, each a 28-byte big-endian header
//   sync word 0xEDA1DA01 (u32), event number (i64), timestamp µs (i64),
//   channel length (u32), data length (u32)
// followed by the channel name (not NUL-terminated) and the message bytes (which start with the
// type's 8-byte fingerprint). Sessions (recorded humans, generated from motion capture) are such
// logs, so the real LCM tools play what we write and we read what they record; tests check both
// directions against Debian's lcm-logger and lcm-logplayer.
//
// The reader works on a buffer, so it can be fuzzed, and never trusts a length: a bad sync word
// or an impossible header makes it search for the next sync word (as LCM's own reader does),
// and a last event cut short (a recorder killed mid-write) ends the log. Both are counted in
// LogReadStats, with the first problem described, so callers decide whether that is an error.
// Nothing here knows message types; see skeleton_session.hpp for decoding.
//
// Thread safety: a LogReader or LogWriter is used by one thread at a time.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dynzone::perception {

inline constexpr std::uint32_t kLogSyncWord = 0xEDA1DA01;
inline constexpr std::size_t kLogHeaderBytes = 28;
/// Longest channel name the reader accepts (LCM itself allows 63 bytes); a longer one means a
/// corrupt header.
inline constexpr std::size_t kLogMaxChannelBytes = 255;

/// One event; channel and data point into the reader's buffer.
struct LogEvent {
  std::int64_t event_number = 0;
  std::int64_t timestamp_us = 0;  ///< Receipt (or publish) time, µs since the epoch.
  std::string_view channel;
  std::span<const std::uint8_t> data;
  std::size_t offset = 0;  ///< Byte offset of the event's header in the log.
};

/// What the reader had to skip.
struct LogReadStats {
  std::int64_t events = 0;  ///< Valid events returned.
  std::int64_t resyncs =
      0;  ///< Corrupt headers (bad sync word, channel length 0 or > 255, lengths past the end) skipped by searching for the next sync word.
  std::int64_t bytes_skipped = 0;  ///< Bytes passed over while resynchronising or in a truncated tail.
  bool truncated_tail = false;     ///< The log ends inside an event (header or body).
  std::string first_problem;       ///< e.g. "bad sync word 0x00000000 at byte 1234"; empty if none.

  [[nodiscard]] bool clean() const { return resyncs == 0 && !truncated_tail; }
};

/// Reads events from a log held in memory. The buffer must outlive the reader and its events.
class LogReader {
 public:
  explicit LogReader(std::span<const std::uint8_t> log) : log_(log) {}

  /// The next valid event, or nullopt at the end of the log.
  std::optional<LogEvent> next();

  [[nodiscard]] const LogReadStats& stats() const { return stats_; }

 private:
  void note_problem(const std::string& what);
  // Offset of the next sync word at or after `from`, or the log size if there is none.
  std::size_t find_sync(std::size_t from) const;

  std::span<const std::uint8_t> log_;
  std::size_t pos_ = 0;
  LogReadStats stats_;
};

/// Appends one event in the log format to `out`.
void append_log_event(std::vector<std::uint8_t>& out, std::int64_t event_number, std::int64_t timestamp_us, std::string_view channel,
                      std::span<const std::uint8_t> data);

/// Writes a log file event by event, numbering events from 0 as lcm-logger does.
class LogWriter {
 public:
  /// Creates (truncates) the file; throws std::runtime_error naming the path on failure.
  explicit LogWriter(const std::string& path);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Appends one event. Throws std::invalid_argument for a channel that is empty or longer than
  /// kLogMaxChannelBytes, std::runtime_error naming the path on a write error.
  void write(std::int64_t timestamp_us, std::string_view channel, std::span<const std::uint8_t> data);
  /// Pushes buffered events to the operating system; throws on error.
  void flush();
  /// Flushes and closes; throws on error. The destructor closes without throwing.
  void close();

  [[nodiscard]] std::int64_t events_written() const { return next_event_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::int64_t next_event_ = 0;
  std::vector<std::uint8_t> buffer_;
};

/// Largest file read_file_bytes() reads [bytes]: about 29 h of a 30 Hz tracker seeing one person
/// (337 bytes a list), and bounded memory for anything larger.
inline constexpr std::uintmax_t kMaxLogFileBytes = std::uintmax_t{1} << 30;

/// Reads a whole file into memory; throws std::runtime_error naming the path when it is missing,
/// a directory, not a regular file (/dev/zero, a FIFO), larger than kMaxLogFileBytes, or unreadable.
[[nodiscard]] std::vector<std::uint8_t> read_file_bytes(const std::string& path);

}  // namespace dynzone::perception
