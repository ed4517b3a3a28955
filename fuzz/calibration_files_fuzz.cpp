// Fuzzes the calibration file and camera_info readers (calibration/calibration_file.hpp,
// calibration/camera_info_file.hpp). The first input byte picks the reader, the rest is the file.
// Oracle: any input either parses or throws std::runtime_error; what parses passes validate()
// again (the plausibility limits hold), and a calibration written back reads back the same.
#include "calibration/calibration_file.hpp"
#include "calibration/camera_info_file.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dynzone::calibration;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if ((data[0] & 1) == 0) {
      const CameraCalibration c = parse_calibration(text, "fuzz.yaml");
      c.validate("fuzz.yaml");
      if (!(c.X_BaseCamera.translation().norm() <= kMaxCameraDistance_m)) std::abort();
      const CameraCalibration back = parse_calibration(calibration_yaml(c), "again.yaml");
      if (!back.X_BaseCamera.isApprox(c.X_BaseCamera, 1e-12) || back.provenance.views != c.provenance.views) std::abort();
    } else {
      const CameraIntrinsics k = parse_camera_info(text, "fuzz.yaml");
      k.validate("fuzz.yaml");
      if (k.width_px > kMaxImageSide_px || k.height_px > kMaxImageSide_px) std::abort();
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
