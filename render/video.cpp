#include "render/video.hpp"

#include "render/image_io.hpp"

#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace dynzone::render {

void VideoParams::validate() const {
  auto bad = [](const std::string& field, const std::string& value, const char* rule) {
    throw std::invalid_argument("video: " + field + " = " + value + " " + rule);
  };
  if (width_px <= 0 || width_px % 2 != 0) bad("width_px", std::to_string(width_px), "must be > 0 and even");
  if (height_px <= 0 || height_px % 2 != 0) bad("height_px", std::to_string(height_px), "must be > 0 and even");
  if (!(std::isfinite(fps) && fps > 0 && fps <= 1000)) {
    std::ostringstream value;
    value << fps;
    bad("fps", value.str(), "must lie in (0, 1000]");
  }
  if (fourcc.size() != 4) bad("fourcc", "'" + fourcc + "'", "must have four characters, e.g. avc1 or mp4v");
}

struct Mp4Writer::Impl {
  cv::VideoWriter writer;
};

Mp4Writer::Mp4Writer(const std::string& path, const VideoParams& params) : impl_(std::make_unique<Impl>()), path_(path), params_(params) {
  params.validate();
  std::string extension = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".mp4") throw std::runtime_error("cannot write video '" + path + "': the file name must end in .mp4");
  ensure_writable_file(path, "video");
  const int code = cv::VideoWriter::fourcc(params.fourcc[0], params.fourcc[1], params.fourcc[2], params.fourcc[3]);
  bool opened = false;
  try {
    opened = impl_->writer.open(path, cv::CAP_FFMPEG, code, params.fps, cv::Size(params.width_px, params.height_px));
  } catch (const cv::Exception&) {
    opened = false;  // reported below with the codec's name
  }
  if (!opened) {
    std::remove(path.c_str());  // the empty file ensure_writable_file left
    throw std::runtime_error("cannot write video '" + path + "': codec '" + params.fourcc +
                             "' is not available in this OpenCV/FFmpeg build for MP4 (avc1 and mp4v work on Debian 12)");
  }
}

Mp4Writer::~Mp4Writer() { close(); }

void Mp4Writer::write(const ImageBgr8& frame) {
  if (!impl_->writer.isOpened()) throw std::logic_error("video '" + path_ + "': write() after close()");
  if (frame.width_px != params_.width_px || frame.height_px != params_.height_px)
    throw std::invalid_argument("video '" + path_ + "': frame is " + std::to_string(frame.width_px) + "x" +
                                std::to_string(frame.height_px) + ", the video is " + std::to_string(params_.width_px) + "x" +
                                std::to_string(params_.height_px));
  const cv::Mat mat(frame.height_px, frame.width_px, CV_8UC3, const_cast<std::uint8_t*>(frame.data.data()));
  impl_->writer.write(mat);
  ++frames_;
}

void Mp4Writer::close() {
  if (impl_->writer.isOpened()) impl_->writer.release();
}

}  // namespace dynzone::render
