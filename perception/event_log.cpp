#include "perception/event_log.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

namespace dynzone::perception {
namespace {

std::uint64_t read_be(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

void put_be(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::string hex32(std::uint64_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08" PRIx64, v);
  return text;
}

}  // namespace

void LogReader::note_problem(const std::string& what) {
  if (stats_.first_problem.empty()) stats_.first_problem = what;
}

std::size_t LogReader::find_sync(std::size_t from) const {
  for (std::size_t p = from; p + 4 <= log_.size(); ++p)
    if (read_be(log_.data() + p, 4) == kLogSyncWord) return p;
  return log_.size();
}

std::optional<LogEvent> LogReader::next() {
  while (pos_ < log_.size()) {
    const std::size_t left = log_.size() - pos_;
    const std::uint8_t* h = log_.data() + pos_;
    if (left < 4 || read_be(h, 4) != kLogSyncWord) {
      const std::size_t sync = find_sync(pos_ + 1);
      if (left >= 4) {
        note_problem("bad sync word " + hex32(read_be(h, 4)) + " at byte " + std::to_string(pos_));
        ++stats_.resyncs;
      } else {
        note_problem("log ends inside an event header at byte " + std::to_string(pos_));
        stats_.truncated_tail = true;
      }
      stats_.bytes_skipped += static_cast<std::int64_t>(sync - pos_);
      pos_ = sync;
      continue;
    }
    if (left < kLogHeaderBytes) {
      note_problem("log ends inside the event header at byte " + std::to_string(pos_));
      stats_.truncated_tail = true;
      stats_.bytes_skipped += static_cast<std::int64_t>(left);
      pos_ = log_.size();
      break;
    }
    const std::uint64_t channel_bytes = read_be(h + 20, 4);
    const std::uint64_t data_bytes = read_be(h + 24, 4);
    const std::uint64_t body = channel_bytes + data_bytes;
    const bool bad_channel = channel_bytes == 0 || channel_bytes > kLogMaxChannelBytes;
    if (bad_channel || body > left - kLogHeaderBytes) {
      // A length past the end is a truncated last event unless another event follows, in which
      // case this header is corrupt and reading resumes there.
      const std::size_t sync = find_sync(pos_ + 4);
      const std::string where = " at byte " + std::to_string(pos_);
      if (!bad_channel && sync == log_.size()) {
        note_problem("last event" + where + " needs " + std::to_string(body) + " bytes after its header, " +
                     std::to_string(left - kLogHeaderBytes) + " left (truncated log)");
        stats_.truncated_tail = true;
      } else {
        note_problem(bad_channel ? "channel length " + std::to_string(channel_bytes) + where + " is not in 1.." +
                                       std::to_string(kLogMaxChannelBytes)
                                 : "event" + where + " has lengths past the end of the log");
        ++stats_.resyncs;
      }
      stats_.bytes_skipped += static_cast<std::int64_t>(sync - pos_);
      pos_ = sync;
      continue;
    }
    LogEvent e;
    e.offset = pos_;
    e.event_number = static_cast<std::int64_t>(read_be(h + 4, 8));
    e.timestamp_us = static_cast<std::int64_t>(read_be(h + 12, 8));
    const auto* channel = reinterpret_cast<const char*>(h + kLogHeaderBytes);
    e.channel = std::string_view(channel, channel_bytes);
    e.data = log_.subspan(pos_ + kLogHeaderBytes + channel_bytes, data_bytes);
    pos_ += kLogHeaderBytes + body;
    ++stats_.events;
    return e;
  }
  return std::nullopt;
}

void append_log_event(std::vector<std::uint8_t>& out, std::int64_t event_number, std::int64_t timestamp_us, std::string_view channel,
                      std::span<const std::uint8_t> data) {
  put_be(out, kLogSyncWord, 4);
  put_be(out, static_cast<std::uint64_t>(event_number), 8);
  put_be(out, static_cast<std::uint64_t>(timestamp_us), 8);
  put_be(out, channel.size(), 4);
  put_be(out, data.size(), 4);
  out.insert(out.end(), channel.begin(), channel.end());
  out.insert(out.end(), data.begin(), data.end());
}

LogWriter::LogWriter(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "wb")) {
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create log: " + std::strerror(errno));
}

LogWriter::~LogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void LogWriter::write(std::int64_t timestamp_us, std::string_view channel, std::span<const std::uint8_t> data) {
  if (channel.empty() || channel.size() > kLogMaxChannelBytes)
    throw std::invalid_argument("log channel '" + std::string(channel) + "' must have 1.." + std::to_string(kLogMaxChannelBytes) +
                                " bytes");
  if (data.size() > 0xFFFFFFFFu) throw std::invalid_argument("log event larger than 4 GiB");
  if (file_ == nullptr) throw std::runtime_error(path_ + ": log already closed");
  buffer_.clear();
  append_log_event(buffer_, next_event_, timestamp_us, channel, data);
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  ++next_event_;
}

void LogWriter::flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) throw std::runtime_error(path_ + ": flush failed: " + std::strerror(errno));
}

void LogWriter::close() {
  if (file_ == nullptr) return;
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0) throw std::runtime_error(path_ + ": close failed: " + std::strerror(errno));
}

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  // The size is known before reading, so /dev/zero, a FIFO or a huge file never grows memory.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw std::runtime_error(path + ": cannot open: no such file");
  if (std::filesystem::is_directory(status)) throw std::runtime_error(path + ": is a directory, not a log file");
  if (!std::filesystem::is_regular_file(status)) throw std::runtime_error(path + ": is not a regular file (a device, FIFO or socket)");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read its size: " + ec.message());
  if (size > kMaxLogFileBytes)
    throw std::runtime_error(path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(kMaxLogFileBytes) +
                             " a log may have");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) throw std::runtime_error(path + ": read error (the file shrank while read?)");
  return bytes;
}

}  // namespace dynzone::perception
