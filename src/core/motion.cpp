#include "robust_grasp_primitive/core/motion.h"

#include <algorithm>
#include <cmath>

namespace robust_grasp_primitive {

PalmMotion::PalmMotion(const Pose& from, const Pose& to, double start_time_s,
                       double linear_speed_m_s, double angular_speed_rad_s)
    : from_(from),
      to_(to),
      start_s_(start_time_s),
      linear_speed_m_s_(linear_speed_m_s),
      angular_speed_rad_s_(angular_speed_rad_s) {
  const double distance = (to.position_m - from.position_m).norm();
  const double angle = from.orientation.angularDistance(to.orientation);
  const double t_lin = linear_speed_m_s > 0.0 ? distance / linear_speed_m_s : 0.0;
  const double t_ang = angular_speed_rad_s > 0.0 ? angle / angular_speed_rad_s : 0.0;
  // Cruise time plus one ramp: the profile below accelerates for ramp_s_ and decelerates for
  // ramp_s_, covering the same distance as a cruise of (duration - ramp).
  const double cruise = std::max(t_lin, t_ang);
  ramp_s_ = cruise > 0.0 ? std::min(kRampS, cruise) : 0.0;
  duration_s_ = cruise > 0.0 ? cruise + ramp_s_ : 0.0;
}

double PalmMotion::progress(double time_s) const {
  // Trapezoidal speed profile: an arm cannot jump to speed, and a velocity step would read
  // on the compliant wrist as a spurious contact force.
  const double t = std::clamp(time_s - start_s_, 0.0, duration_s_);
  const double T = duration_s_;
  const double r = ramp_s_;
  const double v = 1.0 / (T - r);  // cruise speed in progress units per second
  if (r <= 0.0) return t / T;
  if (t < r) return 0.5 * v * t * t / r;
  if (t > T - r) return 1.0 - 0.5 * v * (T - t) * (T - t) / r;
  return 0.5 * v * r + v * (t - r);
}

PalmMotion PalmMotion::resumedFrom(const Pose& at, double time_s) const {
  if (finished(time_s)) return *this;
  return PalmMotion(at, to_, time_s, linear_speed_m_s_, angular_speed_rad_s_);
}

PalmMotion PalmMotion::hold(const Pose& at, double time_s) {
  return PalmMotion(at, at, time_s, 1.0, 1.0);
}

Pose PalmMotion::setpoint(double time_s) const {
  if (duration_s_ <= 0.0 || time_s >= start_s_ + duration_s_) return to_;
  const double s = std::clamp(progress(time_s), 0.0, 1.0);
  Pose p;
  p.position_m = from_.position_m + s * (to_.position_m - from_.position_m);
  p.orientation = from_.orientation.slerp(s, to_.orientation).normalized();
  return p;
}

Pose offsetInHandFrame(const Pose& pose, const Eigen::Vector3d& offset_m) {
  Pose p = pose;
  p.position_m += pose.orientation * offset_m;
  return p;
}

Pose rotateInHandFrame(const Pose& pose, const Eigen::Vector3d& axis, double angle_rad,
                       const Eigen::Vector3d& pivot_m) {
  const Eigen::Isometry3d world_T_palm = pose.toIsometry();
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.translate(pivot_m);
  delta.rotate(Eigen::AngleAxisd(angle_rad, axis.normalized()));
  delta.translate(-pivot_m);
  return Pose::fromIsometry(world_T_palm * delta);
}

WristCommand poseCommand(const Pose& setpoint, double time_s) {
  WristCommand c;
  c.time_s = time_s;
  c.mode = WristCommand::Mode::kPose;
  c.target = setpoint;
  // The setpoint itself moves at the planned speed; let the arm track it at full speed.
  c.max_linear_speed_m_s = 0.5;
  c.max_angular_speed_rad_s = 1.5;
  return c;
}

}  // namespace robust_grasp_primitive
