#pragma once
// Writing rendered images to disk as PNG: colour as 8-bit BGR, depth as 16-bit grey (mm, the
// format depth cameras and ROS tools read), labels as 8-bit grey. Errors throw
// std::runtime_error naming the file and the reason (missing directory, permission, encoder).

#include "render/image.hpp"

#include <string>

namespace dynzone::render {

void write_png(const std::string& path, const ImageBgr8& image);
void write_png(const std::string& path, const ImageDepthMm& image);
void write_png(const std::string& path, const ImageLabel& image);

/// Creates (or truncates) the file at `path` to prove it can be written, so that a writer fails
/// up front with "cannot write <what> '<path>': <reason>" rather than after hours of rendering.
void ensure_writable_file(const std::string& path, const std::string& what);

}  // namespace dynzone::render
