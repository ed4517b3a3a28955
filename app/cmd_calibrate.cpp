// `dynzone calibrate detect|intrinsics|extrinsics|wizard|show`: camera calibration from the command
// line. The work is in calibration/ (docs/calibration.md is the user guide); this file maps flags
// onto its parameter structs and prints results.
#include "app/cli.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/camera_info_file.hpp"
#include "calibration/image.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/pose_estimation.hpp"
#include "calibration/tag_detector.hpp"
#include "calibration/wizard.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace dynzone::app {
namespace {

namespace cal = dynzone::calibration;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Detector flags shared by detect and the extrinsics commands.
struct DetectorFlags {
  cal::TagDetectorParams params;
  int refine_edges = 1;
  void add_to(CLI::App& cmd) {
    std::string families;
    for (const auto& name : cal::tag_family_names()) families += (families.empty() ? "" : ", ") + name;
    cmd.add_option("--family", params.family, "tag family: " + families)->capture_default_str();
    cmd.add_option("--decimate", params.decimate, "quad_decimate: find quads on an image this many times smaller")->capture_default_str();
    cmd.add_option("--sigma", params.sigma_px, "quad_sigma: Gaussian blur [px] before quad detection")->capture_default_str();
    cmd.add_option("--refine-edges", refine_edges, "snap quad edges to gradients (0 or 1)")->check(CLI::Range(0, 1))->capture_default_str();
    cmd.add_option("--threads", params.threads, "detector threads")->capture_default_str();
    cmd.add_option("--max-hamming", params.max_hamming, "bit errors corrected (0..3)")->capture_default_str();
  }
  cal::TagDetectorParams get() const {
    cal::TagDetectorParams p = params;
    p.refine_edges = refine_edges != 0;
    return p;
  }
};

std::string pose_text(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  char text[160];
  std::snprintf(text, sizeof text, "xyz %.4f %.4f %.4f m, q(wxyz) %.5f %.5f %.5f %.5f", X.translation().x(), X.translation().y(),
                X.translation().z(), q.w(), q.x(), q.y(), q.z());
  return text;
}

nlohmann::json pose_json(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{"translation_m", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

// ---- detect -------------------------------------------------------------------------------------

struct DetectOptions {
  std::vector<std::string> images;
  DetectorFlags detector;
  bool json = false;
  std::string intrinsics;
  double tag_size_m = 0.0;
  std::string pose_method = "apriltag";
};

void run_detect(const DetectOptions& o) {
  const bool with_pose = !o.intrinsics.empty();
  if (with_pose != (o.tag_size_m > 0.0)) {
    throw std::runtime_error("calibrate detect: tag poses need both --intrinsics and --tag-size-m");
  }
  cal::CameraIntrinsics intrinsics;
  const cal::TagPoseMethod method = cal::parse_tag_pose_method(o.pose_method);
  if (with_pose) intrinsics = cal::read_camera_info_file(o.intrinsics);
  const cal::TagDetector detector(o.detector.get());
  nlohmann::json report = nlohmann::json::array();
  std::vector<std::string> empty;
  for (const std::string& path : o.images) {
    const cal::GrayImage image = cal::load_gray_image(path);
    if (with_pose && (image.width_px != intrinsics.width_px || image.height_px != intrinsics.height_px)) {
      throw std::runtime_error("image '" + path + "' is " + std::to_string(image.width_px) + "x" + std::to_string(image.height_px) +
                               " but " + o.intrinsics + " is for " + std::to_string(intrinsics.width_px) + "x" +
                               std::to_string(intrinsics.height_px));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<cal::TagDetection> found = detector.detect(image);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (found.empty()) empty.push_back(path);
    nlohmann::json entry = {{"image", path},
                            {"width_px", image.width_px},
                            {"height_px", image.height_px},
                            {"detect_ms", ms},
                            {"detections", nlohmann::json::array()}};
    if (!o.json) std::printf("%s: %dx%d, %zu detections, %.1f ms\n", path.c_str(), image.width_px, image.height_px, found.size(), ms);
    for (const auto& d : found) {
      nlohmann::json det = {{"family", d.family},
                            {"id", d.id},
                            {"hamming", d.hamming},
                            {"decision_margin", d.decision_margin},
                            {"center_px", {d.center_px.x(), d.center_px.y()}},
                            {"corners_px", nlohmann::json::array()}};
      for (const auto& c : d.corners_px) det["corners_px"].push_back({c.x(), c.y()});
      if (!o.json) {
        std::printf("  %s id %d  hamming %d  margin %.1f  centre (%.2f, %.2f)  corners", d.family.c_str(), d.id, d.hamming,
                    d.decision_margin, d.center_px.x(), d.center_px.y());
        for (const auto& c : d.corners_px) std::printf(" (%.2f, %.2f)", c.x(), c.y());
        std::printf("\n");
      }
      if (with_pose) {
        const cal::TargetPose pose = cal::estimate_tag_pose(d, intrinsics, o.tag_size_m, method);
        det["X_CameraTag"] = pose_json(pose.X_CameraTarget);
        det["reprojection_rms_px"] = pose.reprojection_rms_px;
        if (!o.json) {
          std::printf("    X_CameraTag %s, reprojection %.3f px (%s)\n", pose_text(pose.X_CameraTarget).c_str(), pose.reprojection_rms_px,
                      cal::to_string(method).c_str());
        }
      }
      entry["detections"].push_back(det);
    }
    report.push_back(entry);
  }
  if (o.json) {
    const nlohmann::json out = {{"pixel_convention", "pixel centre at integer coordinates (OpenCV, ROS)"},
                                {"corner_order", "bottom-left, bottom-right, top-right, top-left of the printed tag"},
                                {"images", report}};
    std::cout << out.dump(2) << "\n";
  }
  if (!empty.empty()) {
    std::string list;
    for (const auto& p : empty) list += (list.empty() ? "'" : ", '") + p + "'";
    throw std::runtime_error("no " + o.detector.params.family + " tag found in " + list);
  }
}

// ---- intrinsics ---------------------------------------------------------------------------------

struct IntrinsicsOptions {
  std::string images;
  std::string board;
  std::string family = "tag36h11";
  cal::IntrinsicsParams params;
  std::string camera_name = "camera";
  std::string out = "camera.yaml";
};

void run_intrinsics(const IntrinsicsOptions& o) {
  const cal::BoardSpec board = cal::parse_board_spec(o.board, o.family);
  std::vector<cal::NamedImage> views;
  for (const auto& path : cal::list_image_files(o.images)) views.push_back({path.filename().string(), cal::load_gray_image(path)});
  const cal::IntrinsicsResult r = cal::calibrate_intrinsics(views, board, o.params);
  const cal::CameraIntrinsics& k = r.intrinsics;
  std::printf("board        %s\nviews        %zu used of %zu\n", r.board.c_str(), r.views.size(), views.size());
  std::printf("image        %dx%d px\n", k.width_px, k.height_px);
  std::printf("fx, fy       %.3f, %.3f px  (1 sigma %.2f, %.2f)\n", k.fx_px, k.fy_px, r.sigma_fx_fy_cx_cy_px[0], r.sigma_fx_fy_cx_cy_px[1]);
  std::printf("cx, cy       %.3f, %.3f px  (1 sigma %.2f, %.2f)\n", k.cx_px, k.cy_px, r.sigma_fx_fy_cx_cy_px[2], r.sigma_fx_fy_cx_cy_px[3]);
  std::printf("plumb_bob    k1 %.5f  k2 %.5f  p1 %.6f  p2 %.6f  k3 %.5f\n", k.distortion[0], k.distortion[1], k.distortion[2],
              k.distortion[3], k.distortion[4]);
  std::printf("RMS          %.3f px\n", r.rms_px);
  for (const auto& v : r.views) std::printf("  %-24s %.3f px (%d points)\n", v.view.c_str(), v.rms_px, v.points);
  for (const auto& s : r.skipped) std::printf("  %-24s skipped: %s\n", s.view.c_str(), s.reason.c_str());
  cal::write_camera_info_file(o.out, r, o.camera_name);
  std::printf("wrote        %s\n", o.out.c_str());
}

// ---- extrinsics / wizard ------------------------------------------------------------------------

struct WizardOptions {
  cal::WizardConfig config;
  DetectorFlags detector;
  std::string intrinsics, intrinsics_images, intrinsics_board, intrinsics_out, method, board, target_pose, images, poses, handeye_method,
      out;
  double target_sigma_deg = 0.5;
  double workspace_distance_m = 0.0;
  double max_time_offset_ms = 20.0;
  std::string robot_log, urdf = default_urdf_path(), robot_params = default_params_path();
  bool non_interactive = false;

  void add_to(CLI::App& cmd, bool wizard) {
    detector.params.decimate = 1.0;  // Full resolution: corner accuracy matters more than speed here.
    cmd.add_option("--intrinsics", intrinsics, "camera_info YAML (from `calibrate intrinsics` or ROS)");
    cmd.add_option("--intrinsics-images", intrinsics_images, "folder of board images to calibrate the intrinsics from first");
    cmd.add_option("--intrinsics-board", intrinsics_board, "board in those images (chessboard:9x6:0.025, taggrid:...)");
    cmd.add_option("--intrinsics-out", intrinsics_out, "also write the intrinsics calibrated here as camera_info YAML");
    cmd.add_flag("--fix-aspect-ratio", config.intrinsics_params.fix_aspect_ratio, "intrinsics: estimate one focal length");
    cmd.add_option("--method", method, "target (tag at a measured pose) or handeye (tag on the flange)");
    cmd.add_option("--board", board, "tag:ID:SIZE_M or taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID]; size = black square edge");
    cmd.add_option("--target-pose", target_pose, "target: measured X_BaseBoard as \"x y z qw qx qy qz\" (metres)");
    cmd.add_option("--target-sigma-m", config.target.target_sigma_translation_m, "target: 1-sigma error of that position [m]")
        ->capture_default_str();
    cmd.add_option("--target-sigma-deg", target_sigma_deg, "target: 1-sigma error of that orientation [deg]")->capture_default_str();
    cmd.add_option("--images", images, "folder of the extrinsics views");
    cmd.add_option("--poses", poses, "handeye: robot pose file, one X_BaseFlange per image (see docs/calibration.md)");
    cmd.add_option("--robot-log", robot_log,
                   "handeye: LCM log of a calibration session (robot state + images), instead of --images/--poses");
    cmd.add_option("--status-channel", config.robot_log_params.status_channel, "handeye: channel of drake.lcmt_panda_status")
        ->capture_default_str();
    cmd.add_option("--image-channel", config.robot_log_params.image_channel, "handeye: channel of bot_core.image_t")->capture_default_str();
    cmd.add_option("--max-time-offset-ms", max_time_offset_ms, "handeye log: a robot state this close to each image [ms]")
        ->capture_default_str();
    cmd.add_option("--rest-speed-radps", config.robot_log_params.max_joint_speed_radps,
                   "handeye log/live: robot at rest when every |qd| is below this [rad/s]")
        ->capture_default_str();
    cmd.add_option("--urdf", urdf, "handeye log/live: robot URDF for the flange pose")->capture_default_str();
    cmd.add_option("--params", robot_params, "handeye log/live: robot parameter YAML")->capture_default_str();
    if (wizard) {
      cmd.add_flag("--live", config.live, "handeye: capture views live from LCM (robot state + camera images)");
      cmd.add_option("--lcm-url", config.lcm_url, "live: liblcm URL (default: LCM's, udpm://239.255.76.67:7667?ttl=0)");
      cmd.add_flag("--auto-capture", config.auto_capture,
                   "live: take a view whenever the robot has been at rest for --rest-time-s with the board seen");
      cmd.add_option("--rest-time-s", config.capture_rest_s, "live: at rest this long before a view [s]")->capture_default_str();
      cmd.add_option("--live-timeout-s", config.live_timeout_s, "live: stop when the bus is silent this long [s]")->capture_default_str();
    }
    cmd.add_option("--handeye-method", handeye_method, "handeye: refine only from tsai|park|horaud|andreff|daniilidis (default: all)");
    cmd.add_option("--min-views", config.hand_eye.min_views, "handeye: views with the board needed")->capture_default_str();
    cmd.add_option("--workspace-distance-m", workspace_distance_m,
                   "distance at which the expected error is stated (default: camera-to-base distance + r_ws)");
    cmd.add_option("--out", out, "calibration file to write");
    if (wizard) cmd.add_flag("--non-interactive", non_interactive, "take everything from flags and files; never ask");
    detector.add_to(cmd);
  }

  cal::WizardConfig get(const CLI::App& cmd, bool interactive) const {
    cal::WizardConfig c = config;
    c.interactive = interactive;
    const auto set = [&](const char* flag) { return cmd.count(flag) > 0; };
    if (set("--intrinsics")) c.intrinsics_file = intrinsics;
    if (set("--intrinsics-images")) c.intrinsics_images = intrinsics_images;
    if (set("--intrinsics-board")) c.intrinsics_board = intrinsics_board;
    if (set("--intrinsics-out")) c.intrinsics_out = intrinsics_out;
    if (set("--method")) c.method = method;
    if (set("--board")) c.board = board;
    if (set("--target-pose")) c.target_pose = target_pose;
    if (set("--images")) c.images = images;
    if (set("--poses")) c.poses = poses;
    if (set("--handeye-method")) c.hand_eye.initial_method = cal::parse_hand_eye_method(handeye_method);
    if (set("--workspace-distance-m")) c.workspace_distance_m = workspace_distance_m;
    if (set("--out")) c.output = out;
    if (set("--robot-log")) c.robot_log = robot_log;
    c.robot_log_params.max_time_offset_s = 1e-3 * max_time_offset_ms;
    if (c.robot_log || c.live) c.flange_kinematics = cal::load_flange_kinematics(urdf, robot_params);
    // A line can be read without blocking: characters already in stdin's stdio buffer (std::cin
    // reads through it and may have buffered several lines; glibc's FILE fields) or on the fd.
    c.input_ready = [] {
      if (stdin->_IO_read_ptr < stdin->_IO_read_end) return true;
      pollfd stdin_fd{STDIN_FILENO, POLLIN, 0};
      return ::poll(&stdin_fd, 1, 0) > 0;
    };
    c.target.target_sigma_rotation_rad = target_sigma_deg / kDegPerRad;
    c.detector = detector.get();
    return c;
  }
};

// ---- show ---------------------------------------------------------------------------------------

void run_show(const std::string& path) {
  const cal::CameraCalibration c = cal::read_calibration_file(path);
  std::printf("file                 %s (valid)\n", path.c_str());
  std::printf("X_BaseCamera         %s\n", pose_text(c.X_BaseCamera).c_str());
  std::printf("intrinsics           %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f px\n", c.intrinsics.width_px, c.intrinsics.height_px,
              c.intrinsics.fx_px, c.intrinsics.fy_px, c.intrinsics.cx_px, c.intrinsics.cy_px);
  std::printf("uncertainty (1 sig.) %.2f mm, %.3f deg\n", 1e3 * c.uncertainty.sigma_translation_m,
              c.uncertainty.sigma_rotation_rad * kDegPerRad);
  std::printf("expected error       %.1f mm at %.2f m: added to xi by the supervisor\n", 1e3 * c.expected_position_error_m,
              c.workspace_distance_m);
  std::printf("provenance           %s, %d views, %s\n                     %s\n", c.provenance.method.c_str(), c.provenance.views,
              c.provenance.date_utc.c_str(), c.provenance.details.c_str());
}

}  // namespace

void add_calibrate_commands(CLI::App& app) {
  CLI::App* calibrate = app.add_subcommand("calibrate", "camera calibration: AprilTag detection, intrinsics, camera-to-robot");
  calibrate->require_subcommand(1);

  auto detect = std::make_shared<DetectOptions>();
  CLI::App* d = calibrate->add_subcommand("detect", "print every AprilTag detection (id, hamming, margin, corners, centre)");
  d->add_option("images", detect->images, "image files")->required();
  detect->detector.add_to(*d);
  d->add_flag("--json", detect->json, "JSON output");
  d->add_option("--intrinsics", detect->intrinsics, "camera_info YAML: also print each tag's pose X_CameraTag");
  d->add_option("--tag-size-m", detect->tag_size_m, "edge of the tags' black square [m] (for poses)");
  d->add_option("--pose-method", detect->pose_method, "apriltag (estimate_tag_pose) or ippe")->capture_default_str();
  d->callback([detect] { run_detect(*detect); });

  auto intr = std::make_shared<IntrinsicsOptions>();
  CLI::App* i = calibrate->add_subcommand("intrinsics", "calibrate intrinsics from board images; write camera_info YAML");
  i->add_option("--images", intr->images, "folder of board images")->required();
  i->add_option("--board", intr->board, "chessboard:COLSxROWS:SQUARE_M (inner corners) or taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID]")
      ->required();
  i->add_option("--family", intr->family, "tag family of a tag grid")->capture_default_str();
  i->add_flag("--fix-aspect-ratio", intr->params.fix_aspect_ratio, "estimate one focal length (fx = fy)");
  i->add_flag("--zero-tangential", intr->params.zero_tangential, "force p1 = p2 = 0");
  i->add_flag("--fix-k3", intr->params.fix_k3, "force k3 = 0");
  i->add_option("--min-views", intr->params.min_views, "views with the board needed")->capture_default_str();
  i->add_option("--camera-name", intr->camera_name, "camera_name in the file")->capture_default_str();
  i->add_option("--out", intr->out, "camera_info YAML to write")->capture_default_str();
  i->callback([intr] {
    intr->params.detector.family = intr->family;
    run_intrinsics(*intr);
  });

  auto extr = std::make_shared<WizardOptions>();
  CLI::App* e = calibrate->add_subcommand("extrinsics", "X_BaseCamera from flags and files (the wizard, non-interactive)");
  extr->add_to(*e, false);
  e->callback([extr, e] { cal::run_wizard(extr->get(*e, false), std::cin, std::cout); });

  auto wiz = std::make_shared<WizardOptions>();
  CLI::App* w = calibrate->add_subcommand("wizard", "guided calibration at the terminal; flags pre-answer its questions");
  wiz->add_to(*w, true);
  w->callback([wiz, w] { cal::run_wizard(wiz->get(*w, !wiz->non_interactive), std::cin, std::cout); });

  auto show = std::make_shared<std::string>();
  CLI::App* s = calibrate->add_subcommand("show", "validate a calibration file and print it");
  s->add_option("file", *show, "calibration YAML")->required();
  s->callback([show] { run_show(*show); });
}

}  // namespace dynzone::app
