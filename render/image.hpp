#pragma once
// Plain image buffers exchanged with the renderer: colour (8-bit BGR), depth (16-bit, mm) and
// label (8-bit body index) images. They are our own types so that the renderer's public headers
// show neither OpenCV nor OSMesa.
//
// Layout: row-major, row 0 at the top, `channels` interleaved values per pixel, no row padding;
// the centre of pixel (col, row) is at image coordinates (col, row), as in OpenCV and ROS.
// Colour channels are in B, G, R order because every consumer (OpenCV's video and image writers,
// bot_core.image_t's PIXEL_FORMAT_BGR) takes that order without a copy.
//
// Value types: cheap to move, copies are deep; not thread-safe to write from two threads.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dynzone::render {

template <typename T, int kChannels>
struct Image {
  static constexpr int channels = kChannels;
  int width_px = 0;
  int height_px = 0;
  std::vector<T> data;  ///< width_px * height_px * channels values.

  Image() = default;
  Image(int width, int height, T fill = T{})
      : width_px(width), height_px(height), data(static_cast<size_t>(width) * height * kChannels, fill) {}

  /// Resizes to width x height; keeps the allocation when the size already matches.
  void resize(int width, int height) {
    width_px = width;
    height_px = height;
    data.resize(static_cast<size_t>(width) * height * kChannels);
  }
  [[nodiscard]] bool empty() const { return data.empty(); }
  T* row(int v) { return data.data() + static_cast<size_t>(v) * width_px * kChannels; }
  const T* row(int v) const { return data.data() + static_cast<size_t>(v) * width_px * kChannels; }
  T& at(int u, int v, int c = 0) { return row(v)[u * kChannels + c]; }
  const T& at(int u, int v, int c = 0) const { return row(v)[u * kChannels + c]; }
};

using ImageBgr8 = Image<std::uint8_t, 3>;      ///< Colour, B G R.
using ImageDepthMm = Image<std::uint16_t, 1>;  ///< Depth along the optical axis (camera z) in mm; 0 = no return.
using ImageLabel = Image<std::uint8_t, 1>;     ///< Which body each pixel shows; see render_scene.hpp.

}  // namespace dynzone::render
