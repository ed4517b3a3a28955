0format: dynzone-camera-calibration
version: 1
X_BaseCamera:
  rotation: [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
  translation_m: [-1.5, 0.2, 1.1]
intrinsics: {image_width_px: 1280, image_height_px: 720, fx_px: 920.5, fy_px: 921.25, cx_px: 641.3, cy_px: 362.7,
             distortion_model: plumb_bob, distortion_coefficients: [-0.1, 0.05, 0.001, -0.002, 0]}
expected_error: {position_error_m: 0.01, workspace_distance_m: 2.5, sigma_translation_m: 0.001, sigma_rotation_deg: 0.05}
provenance: {method: handeye, views: 15, date_utc: "2024-05-01T12:00:00Z", details: "seed for calibration_files_fuzz"}
