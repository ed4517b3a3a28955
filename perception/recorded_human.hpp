#pragma once
// A recorded session as the session runner's human source (`dynzone replay`): the skeleton lists
// of an LCM log (perception/skeleton_session.hpp), turned into the paper's six capsules per person
// (perception/human_capsules.hpp) and delivered at the times the log recorded them.
//
// Time. Session time 0 is the log time of the first skeleton list. Each list reaches the person
// tracker (perception/person_tracker.hpp: people who are not reported are kept and grown) at its log
// time, with its capture time (the tracker's capture_utime, earlier than the log time by the
// tracker's latency; the log time if the list gives none). So a tracker's latency and the camera's
// frame interval enlarge the human's reach by v_h × age, and a gap in the recording longer than
// the supervisor's max_human_gap_s stops the robot (human unknown).
//
// End. By default the recording loops: after its last list (plus one mean frame interval) it
// starts again, so a task longer than the recording still meets a person; the person appears back
// at the recording's start like someone new walking in, and the tracker starts afresh (a new
// scene). With loop = false the session ends with the recording (end_time_s()).
//
// Frames. Lists in the robot base frame (frame_id "panda_link0") are used as they are. Lists in
// any other frame are camera measurements: they need X_BaseCamera (a calibration file), else the
// constructor throws naming the frame.
//
// A person whose torso cannot be placed (no neck and no shoulder) makes that list a fault
// (HumanFault::kUnplaceable): the supervisor stops until a placeable list arrives, fail closed.
//
// Thread contract: one thread calls observe(); it does not allocate (every list's capsules are
// computed in the constructor).

#include "perception/human_capsules.hpp"
#include "perception/skeleton_session.hpp"
#include "perception/human_source.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace dynzone::perception {

struct RecordedHumanParams {
  perception::HumanBodyParams body;
  bool loop = true;                               ///< See "End" above.
  std::optional<Eigen::Isometry3d> X_BaseCamera;  ///< For lists not in the base frame.
  perception::PersonTrackerParams tracker;
};

class RecordedHuman final : public HumanSource {
 public:
  /// Throws std::invalid_argument when the session holds no skeleton list, when a list is in a
  /// frame other than the base and no X_BaseCamera is given, when the log times go backwards, or
  /// when a time stamp lies outside [1970, 2200) (perception::kLatestLogTime_us).
  RecordedHuman(const perception::SkeletonSession& session, const RecordedHumanParams& params);

  void observe(double t_s, HumanObservation& out) override;
  [[nodiscard]] double end_time_s() const override;

  /// Log time of the last list after the first [s].
  [[nodiscard]] double duration_s() const { return frames_.back().receipt_s; }
  /// Loop period: duration plus one mean frame interval [s].
  [[nodiscard]] double period_s() const { return period_s_; }
  [[nodiscard]] int num_lists() const { return static_cast<int>(frames_.size()); }
  /// Lists in which some person could not be placed (each stops the robot until the next good list).
  [[nodiscard]] int unplaceable_lists() const { return unplaceable_; }
  /// Most people in one list.
  [[nodiscard]] int max_people() const { return max_people_; }

 private:
  struct Frame {
    double receipt_s = 0.0;  // log time since the first list
    double capture_s = 0.0;  // capture time on the same axis
    bool placeable = true;
    HumanCapsules capsules;
  };
  std::vector<Frame> frames_;
  RecordedHumanParams params_;
  perception::PersonTracker tracker_;
  size_t next_ = 0;  // the next list to hand to the tracker in this lap
  double period_s_ = 0.0;
  int unplaceable_ = 0;
  int max_people_ = 0;
  long lap_ = -1;
};

}  // namespace dynzone::perception
