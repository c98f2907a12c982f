// A straight-line Cartesian move of the palm, sampled by the controllers each tick: they send
// the setpoint as a WRIST_COMMAND pose, so their commanded pose is always known to them.
#pragma once

#include "robust_grasp_primitive/core/types.h"

namespace robust_grasp_primitive {

class PalmMotion {
 public:
  PalmMotion() = default;
  /// Move from `from` to `to` starting at `start_time_s`, at most `linear_speed_m_s` and
  /// `angular_speed_rad_s`; both parts finish together.
  PalmMotion(const Pose& from, const Pose& to, double start_time_s, double linear_speed_m_s,
             double angular_speed_rad_s);
  /// Stay at `at`.
  static PalmMotion hold(const Pose& at, double time_s);

  Pose setpoint(double time_s) const;
  bool finished(double time_s) const { return time_s >= start_s_ + duration_s_; }
  double durationS() const { return duration_s_; }
  const Pose& target() const { return to_; }
  /// The rest of this motion after the palm was stopped at `at` on its way: from `at` to the
  /// same target at the same speeds, starting from rest at `time_s` with the usual ramp (a
  /// restart at full speed would be a velocity step). A motion already finished at `time_s`
  /// is returned as it is.
  PalmMotion resumedFrom(const Pose& at, double time_s) const;

  /// Acceleration and deceleration time of every move (s).
  static constexpr double kRampS = 0.08;

 private:
  double progress(double time_s) const;
  double ramp_s_ = 0.0;
  Pose from_, to_;
  double start_s_ = 0.0;
  double duration_s_ = 0.0;
  double linear_speed_m_s_ = 0.0, angular_speed_rad_s_ = 0.0;
};

/// `pose` moved by `offset_m` along its own axes (hand frame).
Pose offsetInHandFrame(const Pose& pose, const Eigen::Vector3d& offset_m);
/// `pose` rotated by `angle_rad` about its own axis `axis` (hand frame), about `pivot_m`
/// (a point in the hand frame).
Pose rotateInHandFrame(const Pose& pose, const Eigen::Vector3d& axis, double angle_rad,
                       const Eigen::Vector3d& pivot_m = Eigen::Vector3d::Zero());
/// A WRIST_COMMAND pose target for `setpoint`.
WristCommand poseCommand(const Pose& setpoint, double time_s);

}  // namespace robust_grasp_primitive
