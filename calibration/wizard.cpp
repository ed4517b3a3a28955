#include "calibration/wizard.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <istream>
#include <memory>
#include <numbers>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "calibration/camera_info_file.hpp"
#include "calibration/live_feed.hpp"
#include "calibration/detail/rotation_math.hpp"
#include "calibration/pose_estimation.hpp"
#include "calibration/robot_pose_file.hpp"

namespace dynzone::calibration {
namespace {

enum class Method { kTarget, kHandEye };

// Feedback thresholds (see docs/calibration.md, "What the wizard checks").
constexpr double kSmallTagEdge_px = 60.0;     // Below: pose noise grows fast (measured on rendered tags).
constexpr double kHighReprojection_px = 1.0;  // Above: wrong tag size or intrinsics, or a misdetection.
constexpr double kWeakMargin = 30.0;          // Below: blur or poor lighting.
constexpr double kSamePose_m = 0.002;         // Live: a flange this close to the last view's …
constexpr double kSamePose_rad = 0.0087;      // … and turned less than 0.5 deg is the same pose.

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

std::string count_of(int n, const std::string& noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

std::string pose_text(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector3d t = X.translation();
  return "xyz " + fixed(t.x(), 4) + " " + fixed(t.y(), 4) + " " + fixed(t.z(), 4) + " m, q(wxyz) " + fixed(q.w(), 5) + " " +
         fixed(q.x(), 5) + " " + fixed(q.y(), 5) + " " + fixed(q.z(), 5);
}

Method parse_method(const std::string& text) {
  if (text == "target" || text == "1") return Method::kTarget;
  if (text == "handeye" || text == "2") return Method::kHandEye;
  throw std::invalid_argument("method '" + text + "' is unknown; use target or handeye");
}

TagBoard parse_tag_board(const std::string& text, const std::string& family) {
  const BoardSpec spec = parse_board_spec(text, family);
  if (!std::holds_alternative<TagBoard>(spec)) {
    throw std::invalid_argument("board '" + text + "': extrinsics need a tag board (tag:ID:SIZE_M or taggrid:…), not a chessboard");
  }
  return std::get<TagBoard>(spec);
}

class Session {
 public:
  Session(const WizardConfig& config, std::istream& in, std::ostream& out) : config_(config), in_(in), out_(out) {}

  CameraCalibration run() {
    step_intrinsics();
    step_method_and_board();
    step_views();
    return step_solve_and_write();
  }

 private:
  // The answer to one question: the configured value if there is one (errors propagate), else the
  // user's (asked until it parses), else — non-interactive — an error naming the flag.
  template <class T>
  T answer(const std::optional<std::string>& given, const std::string& flag, const std::string& prompt,
           const std::function<T(const std::string&)>& parse) {
    if (given) return parse(*given);
    if (!config_.interactive) throw std::runtime_error("calibrate: missing " + flag + " (non-interactive mode)");
    for (;;) {
      const std::string text = ask(prompt);
      try {
        return parse(text);
      } catch (const std::exception& e) {
        out_ << "  error: " << e.what() << "\n";
      }
    }
  }

  std::string ask(const std::string& prompt) {
    out_ << prompt << std::flush;
    std::string line;
    if (!std::getline(in_, line)) throw std::runtime_error("calibrate wizard: input ended while waiting for: " + prompt);
    const auto first = line.find_first_not_of(" \t\r");
    const auto last = line.find_last_not_of(" \t\r");
    return first == std::string::npos ? "" : line.substr(first, last - first + 1);
  }

  static std::optional<std::string> as_text(const std::optional<std::filesystem::path>& path) {
    return path ? std::optional<std::string>(path->string()) : std::nullopt;
  }

  void step_intrinsics() {
    out_ << "Step 1/4: camera intrinsics\n";
    std::optional<std::string> given = as_text(config_.intrinsics_file);
    if (!given) given = as_text(config_.intrinsics_images);
    answer<int>(given, "--intrinsics (a camera_info file) or --intrinsics-images with --intrinsics-board",
                "Path of a camera_info YAML file, or of a folder of board images to calibrate from: ", [&](const std::string& text) {
                  if (std::filesystem::is_directory(text)) {
                    calibrate_intrinsics_now(text);
                  } else {
                    intrinsics_ = read_camera_info_file(text);
                    intrinsics_source_ = "camera_info file " + text;
                  }
                  return 0;
                });
    out_ << "  intrinsics " << intrinsics_.width_px << "x" << intrinsics_.height_px << ": fx " << fixed(intrinsics_.fx_px, 2) << ", fy "
         << fixed(intrinsics_.fy_px, 2) << ", cx " << fixed(intrinsics_.cx_px, 2) << ", cy " << fixed(intrinsics_.cy_px, 2) << " px ("
         << intrinsics_source_ << ")\n";
  }

  void calibrate_intrinsics_now(const std::filesystem::path& folder) {
    const BoardSpec board =
        answer<BoardSpec>(config_.intrinsics_board, "--intrinsics-board",
                          "Board in those images (chessboard:COLSxROWS:SQUARE_M or taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID]): ",
                          [&](const std::string& text) { return parse_board_spec(text, config_.detector.family); });
    std::vector<NamedImage> views;
    for (const auto& path : list_image_files(folder)) views.push_back({path.filename().string(), load_gray_image(path)});
    const IntrinsicsResult result = calibrate_intrinsics(views, board, config_.intrinsics_params);
    out_ << "  calibrated from " << result.views.size() << " of " << views.size() << " views, RMS reprojection " << fixed(result.rms_px, 3)
         << " px\n";
    for (const auto& s : result.skipped) out_ << "  skipped '" << s.view << "': " << s.reason << "\n";
    if (config_.intrinsics_out) {
      write_camera_info_file(*config_.intrinsics_out, result);
      out_ << "  wrote " << config_.intrinsics_out->string() << "\n";
    }
    intrinsics_ = result.intrinsics;
    intrinsics_source_ = "calibrated from " + std::to_string(result.views.size()) + " views of " + result.board + " in " + folder.string() +
                         ", RMS " + fixed(result.rms_px, 3) + " px";
  }

  void step_method_and_board() {
    out_ << "Step 2/4: method and target\n";
    method_ = answer<Method>(config_.method, "--method",
                             "How is the tag placed? [1] target: at a measured pose in the robot base frame;"
                             " [2] handeye: on the flange, seen from several robot poses: ",
                             parse_method);
    board_ = answer<TagBoard>(config_.board, "--board",
                              "Tag board (tag:ID:SIZE_M or taggrid:COLSxROWS:TAG_M:GAP_M[:FIRST_ID]; size = black square edge): ",
                              [&](const std::string& text) { return parse_tag_board(text, config_.detector.family); });
    out_ << "  " << (method_ == Method::kTarget ? "target at a measured pose" : "eye-to-hand, board on the flange") << "; "
         << describe(BoardSpec(board_)) << "\n";
    if (method_ == Method::kTarget) {
      X_BaseBoard_ = answer<Eigen::Isometry3d>(
          config_.target_pose, "--target-pose",
          "Measured board pose X_BaseBoard (x y z qw qx qy qz, metres; board frame: centre, x right, y down, z into it): ",
          [](const std::string& text) { return parse_pose(text, "target pose"); });
      out_ << "  X_BaseBoard " << pose_text(X_BaseBoard_) << "\n";
    }
    TagDetectorParams detector_params = config_.detector;
    detector_params.family = board_.family;
    detector_ = std::make_unique<TagDetector>(detector_params);
  }

  void step_views() {
    out_ << "Step 3/4: views\n";
    if (method_ == Method::kHandEye) {
      out_ << "  Move the robot so the board is seen from varied orientations: tilt the flange up to ~30-45 deg\n"
              "  about different axes, both directions, keeping the board large in the image. One image per pose.\n";
      if (config_.robot_log) {
        add_robot_log(*config_.robot_log);
        if (!enough_views()) out_ << "  warning: fewer or less varied views than recommended; the error bound reflects it\n";
        return;
      }
      if (config_.live) {
        capture_live();
        if (!enough_views()) out_ << "  warning: fewer or less varied views than recommended; the error bound reflects it\n";
        return;
      }
      if (config_.poses) load_poses(*config_.poses);
    } else {
      if (config_.robot_log || config_.live) throw std::invalid_argument("--robot-log and --live need --method handeye");
      out_ << "  Keep the camera and the board still; " << config_.recommended_target_views << " images average out image noise.\n";
    }
    if (config_.images) add_folder(*config_.images);
    if (!config_.interactive) {
      if (!enough_views()) out_ << "  warning: fewer or less varied views than recommended; the error bound reflects it\n";
      return;
    }
    prompt_views();
  }

  void load_poses(const std::filesystem::path& path) {
    poses_ = read_robot_pose_file(path);
    poses_source_ = path.string();
    out_ << "  " << count_of(static_cast<int>(poses_.size()), "robot pose") << " from " << poses_source_ << "\n";
  }

  void add_folder(const std::filesystem::path& folder) {
    const std::vector<std::filesystem::path> images = list_image_files(folder);
    if (method_ == Method::kTarget) {
      for (const auto& image : images) add_view_reporting(image, Eigen::Isometry3d::Identity());
      return;
    }
    if (poses_.empty()) {
      const std::string path =
          answer<std::string>(std::nullopt, "--poses", "Robot pose file for these images: ", [](const std::string& text) { return text; });
      load_poses(path);
    }
    for (const auto& posed : pair_images_with_poses(images, poses_, poses_source_)) {
      add_view_reporting(posed.image, posed.X_BaseFlange);
    }
    next_pose_ = poses_.size();
  }

  // Interactive: one view per line until 'done'.
  void prompt_views() {
    for (;;) {
      const std::string hint = method_ == Method::kHandEye && poses_.empty() ? "IMAGE x y z qw qx qy qz" : "IMAGE";
      const std::string line = ask("view " + std::to_string(views_.size() + 1) + " (" + hint + ", or 'done')> ");
      if (line == "done") {
        if (usable_views() >= minimum_views()) return;
        out_ << "  need at least " << minimum_views() << " views with the board, have " << usable_views() << "\n";
        continue;
      }
      if (line.empty()) continue;
      try {
        std::vector<std::string> fields = split_fields(line);
        std::filesystem::path image = fields.front();
        if (config_.images && image.is_relative() && !std::filesystem::exists(image)) image = *config_.images / image;
        fields.erase(fields.begin());
        add_view_reporting(image, method_ == Method::kHandEye ? typed_or_listed_pose(image, fields) : Eigen::Isometry3d::Identity());
      } catch (const std::exception& e) {
        out_ << "  error: " << e.what() << "\n";
      }
    }
  }

  Eigen::Isometry3d typed_or_listed_pose(const std::filesystem::path& image, const std::vector<std::string>& fields) {
    if (!fields.empty()) return parse_pose(fields, "pose of '" + image.filename().string() + "'");
    if (poses_.empty()) throw std::invalid_argument("give the flange pose after the image: IMAGE x y z qw qx qy qz");
    if (!poses_.front().image.empty()) {
      for (const auto& record : poses_) {
        if (record.image == image.filename().string()) return record.X_BaseFlange;
      }
      throw std::invalid_argument(poses_source_ + " has no pose for '" + image.filename().string() + "'");
    }
    if (next_pose_ >= poses_.size()) {
      throw std::invalid_argument("all " + std::to_string(poses_.size()) + " poses of " + poses_source_ + " are used");
    }
    return poses_[next_pose_++].X_BaseFlange;
  }

  // A recorded calibration session: one view per rest period of the robot (robot_log.hpp).
  void add_robot_log(const std::filesystem::path& path) {
    const RobotLogViews log = read_robot_log_file(path, config_.robot_log_params, config_.flange_kinematics);
    views_source_ =
        "robot log " + path.string() + " (" + config_.robot_log_params.status_channel + ", " + config_.robot_log_params.image_channel + ")";
    out_ << "  " << path.string() << ": " << count_of(log.image_events, "image") << " on '" << config_.robot_log_params.image_channel
         << "', " << count_of(log.status_events, "robot state") << " on '" << config_.robot_log_params.status_channel << "'; "
         << count_of(static_cast<int>(log.views.size()), "robot pose") << " at rest with an image";
    if (log.same_pose_images > 0) out_ << " (" << log.same_pose_images << " more images of the same poses not used)";
    out_ << "\n";
    if (!log.note.empty()) out_ << "  note: " << log.note << "\n";
    for (const auto& s : log.skipped) out_ << "  skipped '" << s.view << "': " << s.reason << "\n";
    for (const auto& view : log.views) add_image_view(view.name, view.image, view.X_BaseFlange);
    if (usable_views() < minimum_views()) {
      std::string why;
      for (std::size_t i = 0; i < log.skipped.size() && i < 3; ++i) {
        why += "; '" + log.skipped[i].view + "': " + log.skipped[i].reason;
      }
      if (log.skipped.size() > 3) why += "; and " + std::to_string(log.skipped.size() - 3) + " more";
      throw std::runtime_error("robot log '" + path.string() + "': only " + std::to_string(usable_views()) + " of " +
                               std::to_string(log.image_events) + " images give a view with the board at a robot pose at rest (need " +
                               std::to_string(minimum_views()) + ")" + why);
    }
  }

  bool line_ready() {
    if (config_.input_ready) return config_.input_ready();
    return in_.rdbuf() != nullptr && in_.rdbuf()->in_avail() > 0;
  }

  // Live views over LCM until enough (auto), 'done' (interactive) or a silent bus.
  void capture_live() {
    using Clock = std::chrono::steady_clock;
    LiveFeedParams p;
    p.lcm_url = config_.lcm_url;
    p.status_channel = config_.robot_log_params.status_channel;
    p.image_channel = config_.robot_log_params.image_channel;
    p.max_joint_speed_radps = config_.robot_log_params.max_joint_speed_radps;
    p.num_joints = config_.flange_kinematics.num_joints;
    LiveFeed feed(p);
    views_source_ = "live LCM (" + p.status_channel + ", " + p.image_channel + ")";
    out_ << "  live on " << (p.lcm_url.empty() ? std::string("the default LCM bus") : p.lcm_url) << ": robot state on '" << p.status_channel
         << "', images on '" << p.image_channel << "'\n";
    if (config_.auto_capture) {
      out_ << "  a view is taken each time the robot has been at rest for " << fixed(config_.capture_rest_s, 1)
           << " s with the board in view; then move it to the next pose\n";
    }
    if (config_.interactive) out_ << "  move the robot, let it stop, press Enter to take a view; type 'done' when finished\n";

    const auto rest_us = static_cast<std::int64_t>(std::llround(config_.capture_rest_s * 1e6));
    const auto offset_us = static_cast<std::int64_t>(std::llround(config_.robot_log_params.max_time_offset_s * 1e6));
    std::int64_t image_sequence = 0;
    std::optional<LiveImage> latest;
    LiveSnapshot at_image;  // The state just after the latest image arrived: what the view is paired with.
    std::vector<TagDetection> detections;
    BoardObservation observation;
    std::optional<std::int64_t> captured_rest_start_us;
    std::optional<std::int64_t> first_utime_us;
    bool pending = false;
    auto last_report = Clock::now() - std::chrono::seconds(2);
    for (;;) {
      const LiveSnapshot s = feed.snapshot();
      if (s.has_state && !first_utime_us) first_utime_us = s.state_utime_us;
      bool fresh = false;
      if (auto image = feed.newest_image(image_sequence)) {
        image_sequence = image->sequence;
        if (image->image.width_px != intrinsics_.width_px || image->image.height_px != intrinsics_.height_px) {
          throw std::runtime_error("live image on '" + p.image_channel + "' is " + std::to_string(image->image.width_px) + "x" +
                                   std::to_string(image->image.height_px) + " but the intrinsics are for " +
                                   std::to_string(intrinsics_.width_px) + "x" + std::to_string(intrinsics_.height_px));
        }
        // Paired before detecting: detection takes tens of ms, and the robot may start moving meanwhile.
        at_image = feed.snapshot();
        detections = detector_->detect(image->image);
        observation = observe_tag_board(board_, detections);
        latest = std::move(image);
        fresh = true;
      }
      if (s.seconds_since_message > config_.live_timeout_s) {
        const std::string silent = "no message on '" + p.status_channel + "' or '" + p.image_channel + "' for " +
                                   fixed(config_.live_timeout_s, 1) + " s (" + std::to_string(s.states) + " states, " +
                                   std::to_string(s.images) + " images received";
        if (usable_views() >= minimum_views()) {
          out_ << "  " << silent << "); solving with the " << count_of(usable_views(), "view") << " taken\n";
          return;
        }
        throw std::runtime_error("calibrate --live: " + silent + (s.bad_messages > 0 ? "; last bad message: " + s.last_problem : "") +
                                 "); " + std::to_string(usable_views()) + " views taken, need " + std::to_string(minimum_views()));
      }
      const bool board = latest && observation.points_Board.size() >= 4;
      // The image lies in a rest period of the state received after it: taken rest_us after the robot
      // stopped and not after that state (else it may show the robot moving again).
      const LiveSnapshot& r = at_image;
      const bool settled = latest && r.has_state && r.at_rest && latest->utime_us >= r.rest_start_utime_us + rest_us &&
                           latest->utime_us <= r.state_utime_us + offset_us;
      const bool new_pose = (!captured_rest_start_us || *captured_rest_start_us != r.rest_start_utime_us) &&
                            !(r.has_state && same_as_last_view(config_.flange_kinematics.X_BaseFlange(r.q_rad)));
      if (Clock::now() - last_report >= std::chrono::seconds(1)) {
        last_report = Clock::now();
        report_live(s, latest ? &observation : nullptr, first_utime_us.value_or(0), new_pose);
      }
      if (board && settled && new_pose && (config_.auto_capture || pending)) {
        const std::string name =
            "live view at t " + fixed(1e-6 * static_cast<double>(latest->utime_us - first_utime_us.value_or(0)), 2) + " s";
        add_observed_view(name, detections, config_.flange_kinematics.X_BaseFlange(r.q_rad));
        captured_rest_start_us = r.rest_start_utime_us;
        pending = false;
        if (config_.auto_capture && !config_.interactive && enough_views()) return;
        continue;
      }
      if (config_.interactive && !pending && line_ready()) {
        std::string line;
        if (!std::getline(in_, line)) throw std::runtime_error("calibrate wizard: input ended while capturing live views");
        const auto first = line.find_first_not_of(" \t\r");
        line = first == std::string::npos ? "" : line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
        if (line == "done") {
          if (usable_views() >= minimum_views()) return;
          out_ << "  need at least " << minimum_views() << " views with the board, have " << usable_views() << "\n";
        } else if (line.empty()) {
          pending = true;
          out_ << "  taking a view as soon as the robot is at rest (" << fixed(config_.capture_rest_s, 1)
               << " s) at a new pose with the board in view\n";
        } else {
          out_ << "  press Enter to take a view, or type 'done'\n";
        }
        continue;
      }
      if (!fresh) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // A rest period at the pose of the last view (the robot twitched but did not move on).
  bool same_as_last_view(const Eigen::Isometry3d& X_BaseFlange) const {
    if (views_.empty()) return false;
    const Eigen::Isometry3d& last = views_.back().X_BaseFlange;
    return (last.translation() - X_BaseFlange.translation()).norm() < kSamePose_m &&
           detail::rotation_angle_between_rad(last.linear(), X_BaseFlange.linear()) < kSamePose_rad;
  }

  void report_live(const LiveSnapshot& s, const BoardObservation* observation, std::int64_t first_utime_us, bool new_pose) {
    out_ << "  live: ";
    if (!s.has_state) {
      out_ << "no robot state yet";
    } else {
      out_ << "t " << fixed(1e-6 * static_cast<double>(s.state_utime_us - first_utime_us), 1) << " s, q [";
      for (Eigen::Index i = 0; i < s.q_rad.size(); ++i) out_ << (i ? " " : "") << fixed(s.q_rad[i], 3);
      out_ << "] rad, ";
      if (s.at_rest) {
        out_ << "at rest " << fixed(s.at_rest_s, 1) << " s" << (new_pose ? "" : " (pose already taken: move on)");
      } else {
        out_ << "moving (|qd| " << fixed(s.max_joint_speed_radps, 3) << " rad/s)";
      }
    }
    out_ << "; camera: ";
    if (observation == nullptr) {
      out_ << "no image yet";
    } else if (observation->points_Board.size() < 4) {
      out_ << "board not found";
    } else {
      const TargetPose pose = estimate_board_pose(*observation, intrinsics_);
      out_ << observation->tags_found << " of " << board_.tags.size() << " board tags, edge " << fixed(observation->mean_tag_edge_px, 0)
           << " px, at " << fixed(pose.X_CameraTarget.translation().norm(), 2) << " m";
    }
    out_ << "; " << count_of(usable_views(), "view");
    if (s.bad_messages > 0) out_ << "; " << s.bad_messages << " bad messages, last: " << s.last_problem;
    out_ << "\n";
  }

  // Non-interactive: errors propagate. Interactive: prompt_views() reports them and goes on.
  void add_view_reporting(const std::filesystem::path& path, const Eigen::Isometry3d& X_BaseFlange) {
    add_image_view(path.filename().string(), load_gray_image(path), X_BaseFlange, path.string());
  }

  void add_image_view(const std::string& name, const GrayImage& image, const Eigen::Isometry3d& X_BaseFlange,
                      const std::string& where = {}) {
    if (image.width_px != intrinsics_.width_px || image.height_px != intrinsics_.height_px) {
      throw std::runtime_error("view '" + (where.empty() ? name : where) + "' is " + std::to_string(image.width_px) + "x" +
                               std::to_string(image.height_px) + " but the intrinsics are for " + std::to_string(intrinsics_.width_px) +
                               "x" + std::to_string(intrinsics_.height_px));
    }
    add_observed_view(name, detector_->detect(image), X_BaseFlange);
  }

  void add_observed_view(const std::string& name, const std::vector<TagDetection>& detections, const Eigen::Isometry3d& X_BaseFlange) {
    const BoardObservation obs = observe_tag_board(board_, detections);
    views_.push_back({name, obs, X_BaseFlange});
    out_ << "  view " << views_.size() << " '" << name << "': ";
    if (obs.points_Board.size() < 4) {
      std::set<int> others;
      for (const auto& d : detections) {
        if (board_.index_of(d.id) < 0) others.insert(d.id);
      }
      if (detections.empty()) {
        out_ << "no " << board_.family << " tag found (check focus, lighting, --family); skipped\n";
      } else if (obs.duplicate_ids > 0) {
        out_ << obs.duplicate_ids << " board ids seen more than once (ambiguous); skipped\n";
      } else {
        out_ << "tags seen (ids";
        for (const int id : others) out_ << " " << id;
        out_ << ") are not on the board; skipped\n";
      }
      return;
    }
    const TargetPose pose = estimate_board_pose(obs, intrinsics_);
    out_ << obs.tags_found << " of " << board_.tags.size() << " board tags, edge " << fixed(obs.mean_tag_edge_px, 0)
         << " px, margin >= " << fixed(obs.min_decision_margin, 0) << ", at " << fixed(pose.X_CameraTarget.translation().norm(), 2)
         << " m, reprojection " << fixed(pose.reprojection_rms_px, 2) << " px\n";
    if (obs.mean_tag_edge_px < kSmallTagEdge_px) {
      out_ << "    small in the image: move the board closer or use bigger tags (> 100 px works best)\n";
    }
    if (pose.reprojection_rms_px > kHighReprojection_px) {
      out_ << "    reprojection above " << kHighReprojection_px << " px: check the tag size in --board and the intrinsics\n";
    }
    if (obs.min_decision_margin < kWeakMargin) out_ << "    weak decision margin: check focus and lighting\n";
    report_progress();
  }

  int usable_views() const {
    return static_cast<int>(
        std::count_if(views_.begin(), views_.end(), [](const ExtrinsicsView& v) { return v.observation.points_Board.size() >= 4; }));
  }
  int minimum_views() const { return method_ == Method::kHandEye ? config_.hand_eye.min_views : 1; }

  PoseDiversity diversity() const {
    std::vector<Eigen::Isometry3d> X_BaseFlange;
    for (const auto& v : views_) {
      if (v.observation.points_Board.size() >= 4) X_BaseFlange.push_back(v.X_BaseFlange);
    }
    return pose_diversity(X_BaseFlange, config_.hand_eye.min_pair_rotation_rad);
  }

  bool enough_views() const {
    if (method_ == Method::kTarget) return usable_views() >= config_.recommended_target_views;
    const PoseDiversity d = diversity();
    return d.views >= config_.recommended_hand_eye_views && d.max_relative_rotation_rad >= config_.recommended_rotation_rad &&
           d.axis_spread_rad >= config_.recommended_axis_spread_rad;
  }

  void report_progress() {
    if (method_ == Method::kHandEye) {
      const PoseDiversity d = diversity();
      out_ << "    diversity: " << count_of(d.views, "view") << ", largest rotation " << fixed(deg(d.max_relative_rotation_rad), 0)
           << " deg, axis spread " << fixed(deg(d.axis_spread_rad), 0) << " deg";
      if (!enough_views()) {
        std::vector<std::string> next;
        if (d.views < config_.recommended_hand_eye_views) {
          next.push_back(count_of(config_.recommended_hand_eye_views - d.views, "more view"));
        }
        if (d.max_relative_rotation_rad < config_.recommended_rotation_rad) next.emplace_back("larger rotations");
        if (d.max_relative_rotation_rad > config_.hand_eye.min_pair_rotation_rad) {
          const Eigen::Vector3d& a = d.least_rotated_axis_Flange;
          next.push_back("rotate about the flange axis (" + fixed(a.x(), 2) + ", " + fixed(a.y(), 2) + ", " + fixed(a.z(), 2) + ")");
        }
        out_ << "; next:";
        for (std::size_t i = 0; i < next.size(); ++i) out_ << (i == 0 ? " " : ", ") << next[i];
      }
      out_ << "\n";
    }
    if (!announced_enough_ && enough_views()) {
      announced_enough_ = true;
      out_ << "  enough views for a good solution" << (config_.interactive ? "; add more or type 'done'" : "") << "\n";
    }
  }

  ExtrinsicsResult solve() {
    return method_ == Method::kHandEye ? calibrate_eye_to_hand(views_, intrinsics_, config_.hand_eye)
                                       : calibrate_from_known_target(views_, intrinsics_, [&] {
                                           KnownTargetParams p = config_.target;
                                           p.X_BaseBoard = X_BaseBoard_;
                                           return p;
                                         }());
  }

  void report_solution(const ExtrinsicsResult& r) {
    if (method_ == Method::kHandEye) {
      out_ << "  method        |dt| to final   drot to final   loop residual\n";
      for (const auto& m : r.methods) {
        out_ << "  " << std::left << std::setw(12) << to_string(m.method) << std::right << std::setw(10)
             << fixed(1e3 * (m.X_BaseCamera.translation() - r.X_BaseCamera.translation()).norm(), 2) << " mm" << std::setw(12)
             << fixed(deg(detail::rotation_angle_between_rad(m.X_BaseCamera.linear(), r.X_BaseCamera.linear())), 3) << " deg"
             << std::setw(10) << fixed(1e3 * m.loop_translation_rms_m, 2) << " mm\n";
      }
      out_ << "  refined from " << to_string(r.initial_method) << "; spread of the five methods "
           << fixed(1e3 * r.method_spread_translation_m, 2) << " mm, " << fixed(deg(r.method_spread_rotation_rad), 3) << " deg\n";
      out_ << "  X_FlangeBoard " << pose_text(r.X_AnchorBoard) << "\n";
    }
    const auto worst = std::max_element(r.views.begin(), r.views.end(), [](const ViewResidual& a, const ViewResidual& b) {
      return a.reprojection_rms_px < b.reprojection_rms_px;
    });
    out_ << "  X_BaseCamera " << pose_text(r.X_BaseCamera) << "\n";
    out_ << "  reprojection " << fixed(r.reprojection_rms_px, 3) << " px over " << r.views.size() << " views; worst '" << worst->view
         << "' " << fixed(worst->reprojection_rms_px, 3) << " px, " << fixed(1e3 * worst->translation_m, 2) << " mm, "
         << fixed(deg(worst->rotation_rad), 3) << " deg\n";
    for (const auto& s : r.skipped) out_ << "  skipped '" << s.view << "': " << s.reason << "\n";
  }

  CameraCalibration step_solve_and_write() {
    out_ << "Step 4/4: solve\n";
    ExtrinsicsResult result;
    for (;;) {
      try {
        result = solve();
        break;
      } catch (const std::runtime_error& e) {
        if (!config_.interactive) throw;
        out_ << "  error: " << e.what() << "\n  add views, then 'done'\n";
        prompt_views();
      }
    }
    report_solution(result);

    CameraCalibration cal;
    cal.X_BaseCamera = result.X_BaseCamera;
    cal.intrinsics = intrinsics_;
    cal.uncertainty = result.uncertainty;
    cal.workspace_distance_m = config_.workspace_distance_m.value_or(result.X_BaseCamera.translation().norm() + kWorkspaceRadius_m);
    cal.expected_position_error_m = cal.uncertainty.position_error_bound_m(cal.workspace_distance_m);
    cal.provenance.method = method_ == Method::kHandEye ? "handeye" : "target";
    cal.provenance.views = static_cast<int>(result.views.size());
    cal.provenance.date_utc = utc_now_iso8601();
    std::ostringstream details;
    details << describe(BoardSpec(board_)) << "; intrinsics " << intrinsics_source_;
    if (!views_source_.empty()) details << "; views from " << views_source_;
    details << "; reprojection " << fixed(result.reprojection_rms_px, 3) << " px";
    if (method_ == Method::kHandEye) {
      details << "; refined from " << to_string(result.initial_method) << ", five-method spread "
              << fixed(1e3 * result.method_spread_translation_m, 2) << " mm / " << fixed(deg(result.method_spread_rotation_rad), 3)
              << " deg";
    } else {
      details << "; target pose sigma " << fixed(1e3 * config_.target.target_sigma_translation_m, 1) << " mm / "
              << fixed(deg(config_.target.target_sigma_rotation_rad), 2) << " deg";
    }
    cal.provenance.details = details.str();

    out_ << "  uncertainty (1 sigma): " << fixed(1e3 * cal.uncertainty.sigma_translation_m, 2) << " mm, "
         << fixed(deg(cal.uncertainty.sigma_rotation_rad), 3) << " deg\n";
    out_ << "  expected position error " << fixed(1e3 * cal.expected_position_error_m, 1) << " mm at the workspace distance "
         << fixed(cal.workspace_distance_m, 2) << " m\n";

    const std::filesystem::path path = answer<std::filesystem::path>(
        as_text(config_.output), "--out", "Write the calibration file to [calibration.yaml]: ", [](const std::string& text) {
          return std::filesystem::path(text.empty() ? "calibration.yaml" : text);
        });
    write_calibration_file(path, cal);
    out_ << "wrote " << path.string() << ": `dynzone live` and the overlay renderer read it; the supervisor adds the "
         << fixed(1e3 * cal.expected_position_error_m, 1) << " mm to the uncertainty term xi, so a worse calibration gives larger zones\n";
    return cal;
  }

  const WizardConfig& config_;
  std::istream& in_;
  std::ostream& out_;
  CameraIntrinsics intrinsics_;
  std::string intrinsics_source_;
  Method method_ = Method::kHandEye;
  TagBoard board_;
  Eigen::Isometry3d X_BaseBoard_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<TagDetector> detector_;
  std::vector<RobotPoseRecord> poses_;
  std::string poses_source_;
  std::size_t next_pose_ = 0;
  std::vector<ExtrinsicsView> views_;
  std::string views_source_;  // Where the hand-eye views came from when not image files, for provenance.
  bool announced_enough_ = false;
};

}  // namespace

void WizardConfig::validate() const {
  if (intrinsics_file && intrinsics_images) {
    throw std::invalid_argument("give either --intrinsics or --intrinsics-images, not both");
  }
  if (method) parse_method(*method);
  if (workspace_distance_m && !(std::isfinite(*workspace_distance_m) && *workspace_distance_m > 0.0)) {
    throw std::invalid_argument("--workspace-distance-m = " + std::to_string(*workspace_distance_m) + " must be > 0");
  }
  if (recommended_hand_eye_views < 3) throw std::invalid_argument("recommended_hand_eye_views must be >= 3");
  if (recommended_target_views < 1) throw std::invalid_argument("recommended_target_views must be >= 1");
  const int hand_eye_sources = (images || poses ? 1 : 0) + (robot_log ? 1 : 0) + (live ? 1 : 0);
  if (hand_eye_sources > 1) {
    throw std::invalid_argument("give views by one of --images (with --poses), --robot-log or --live");
  }
  if ((robot_log || live) && !flange_kinematics.X_BaseFlange) {
    throw std::invalid_argument("--robot-log and --live need the robot's forward kinematics (WizardConfig::flange_kinematics)");
  }
  if (live && !interactive && !auto_capture) {
    throw std::invalid_argument("--live without --auto-capture needs the interactive wizard (someone to press Enter)");
  }
  if (!(capture_rest_s > 0.0)) throw std::invalid_argument("--rest-time-s = " + std::to_string(capture_rest_s) + " must be > 0");
  if (!(live_timeout_s > 0.0)) throw std::invalid_argument("--live-timeout-s = " + std::to_string(live_timeout_s) + " must be > 0");
  robot_log_params.validate();
  intrinsics_params.validate();
  detector.validate();
  target.validate();
  hand_eye.validate();
}

CameraCalibration run_wizard(const WizardConfig& config, std::istream& in, std::ostream& out) {
  config.validate();
  return Session(config, in, out).run();
}

}  // namespace dynzone::calibration
