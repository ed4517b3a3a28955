#pragma once
// MP4 video of rendered frames through OpenCV's VideoWriter (FFmpeg backend), for `sim`,
// `replay` and `live` with `--video`.
//
// Codecs, as measured with Debian 12's OpenCV 4.6 and FFmpeg 5.1: fourcc "avc1" (H.264 through
// libx264; plays in browsers and every player) and "mp4v" (MPEG-4 Part 2, built into FFmpeg)
// both work; the default is avc1.
//
// Errors, checked when the writer opens so that a session can carry on without video and record
// why: an unwritable path (missing directory, no permission), a path not ending in ".mp4", or a
// codec the OpenCV/FFmpeg build lacks each throw std::runtime_error naming the path and the
// cause; invalid parameters throw std::invalid_argument naming the field.
//
// Thread contract: one thread writes; write() encodes synchronously (a few ms per 640x480 frame).

#include "render/image.hpp"

#include <memory>
#include <string>

namespace dynzone::render {

struct VideoParams {
  int width_px = 640;           ///< Frame width; > 0 and even (H.264's 4:2:0 chroma).
  int height_px = 480;          ///< Frame height; > 0 and even.
  double fps = 30.0;            ///< Frames per second of the file; in (0, 1000].
  std::string fourcc = "avc1";  ///< Four-character codec code, e.g. "avc1" or "mp4v".

  /// Throws std::invalid_argument("video: fps = 0 must lie in (0, 1000]") and the like.
  void validate() const;
};

class Mp4Writer {
 public:
  /// Opens `path` for writing; throws as described at the top of this file.
  Mp4Writer(const std::string& path, const VideoParams& params);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  /// Appends one frame; throws std::invalid_argument if its size differs from the params', and
  /// std::logic_error after close().
  void write(const ImageBgr8& frame);

  /// Finishes the file (also done by the destructor). Idempotent.
  void close();

  [[nodiscard]] int frames_written() const { return frames_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  VideoParams params_;
  int frames_ = 0;
};

}  // namespace dynzone::render
