#include "render/image_io.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace dynzone::render {
namespace {

template <typename T, int kChannels>
void write_png_mat(const std::string& path, const Image<T, kChannels>& image, int cv_type) {
  if (image.empty()) throw std::runtime_error("cannot write PNG '" + path + "': the image is empty");
  ensure_writable_file(path, "PNG");
  // cv::Mat over the buffer without a copy; imwrite does not modify it.
  const cv::Mat mat(image.height_px, image.width_px, cv_type, const_cast<T*>(image.data.data()));
  bool written = false;
  try {
    written = cv::imwrite(path, mat);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write PNG '" + path + "': " + e.what());
  }
  if (!written) throw std::runtime_error("cannot write PNG '" + path + "': the PNG encoder failed");
}

}  // namespace

void ensure_writable_file(const std::string& path, const std::string& what) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) throw std::runtime_error("cannot write " + what + " '" + path + "': " + std::strerror(errno));
  std::fclose(file);
}

void write_png(const std::string& path, const ImageBgr8& image) { write_png_mat(path, image, CV_8UC3); }
void write_png(const std::string& path, const ImageDepthMm& image) { write_png_mat(path, image, CV_16UC1); }
void write_png(const std::string& path, const ImageLabel& image) { write_png_mat(path, image, CV_8UC1); }

}  // namespace dynzone::render
