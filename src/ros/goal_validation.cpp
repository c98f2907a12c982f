// The action server's goal checks and goal conversion (see the header).
#include "robust_grasp_primitive/ros/goal_validation.h"

#include <cmath>
#include <sstream>

namespace robust_grasp_primitive {
namespace ros_io {
namespace {

constexpr double kUnitQuaternionTolerance = 1e-3;

bool finite(double v) {
  return std::isfinite(v);
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string ValidateGoalFields(const GraspPrimitiveGoal& g, double robust_limit_n,
                               double naive_limit_n) {
  const geometry_msgs::Point& p = g.start_pose.pose.position;
  const geometry_msgs::Quaternion& q = g.start_pose.pose.orientation;
  if (!finite(p.x) || !finite(p.y) || !finite(p.z))
    return "start_pose.pose.position: not finite (NaN or inf)";
  if (!finite(q.x) || !finite(q.y) || !finite(q.z) || !finite(q.w))
    return "start_pose.pose.orientation: not finite (NaN or inf)";
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::abs(norm - 1.0) > kUnitQuaternionTolerance)
    return "start_pose.pose.orientation: not a unit quaternion (norm " + num(norm) + ")";
  if (g.preshape != GraspPrimitiveGoal::CYLINDRICAL && g.preshape != GraspPrimitiveGoal::SPHERICAL)
    return "preshape: unknown value " + std::to_string(g.preshape) +
           " (CYLINDRICAL = 0, SPHERICAL = 1)";
  if (g.controller != GraspPrimitiveGoal::ROBUST && g.controller != GraspPrimitiveGoal::NAIVE)
    return "controller: unknown value " + std::to_string(g.controller) + " (ROBUST = 0, NAIVE = 1)";
  const double limit = g.controller == GraspPrimitiveGoal::NAIVE ? naive_limit_n : robust_limit_n;
  if (!finite(g.max_finger_force)) return "max_finger_force: not finite (NaN or inf)";
  if (g.max_finger_force <= 0.0)
    return "max_finger_force: must be > 0 N (got " + num(g.max_finger_force) + ")";
  if (g.max_finger_force > limit)
    return "max_finger_force: " + num(g.max_finger_force) + " N exceeds the hand's limit of " +
           num(limit) + " N";
  if (!finite(g.approach_distance)) return "approach_distance: not finite (NaN or inf)";
  if (!finite(g.pregrasp_aperture)) return "pregrasp_aperture: not finite (NaN or inf)";
  if (!finite(g.timeout)) return "timeout: not finite (NaN or inf)";
  if (g.timeout < 0.0) return "timeout: must be >= 0 s (0 = default), got " + num(g.timeout);
  if (g.controller == GraspPrimitiveGoal::NAIVE) {
    if (g.approach_distance <= 0.0)
      return "approach_distance: the NAIVE controller needs one > 0 m (got " +
             num(g.approach_distance) + ")";
    if (g.pregrasp_aperture <= 0.0)
      return "pregrasp_aperture: the NAIVE controller needs one > 0 m (got " +
             num(g.pregrasp_aperture) + ")";
  }
  return "";
}

std::string StripLeadingSlash(const std::string& frame_id) {
  return !frame_id.empty() && frame_id[0] == '/' ? frame_id.substr(1) : frame_id;
}

bool IsWorldFrame(const std::string& frame_id, const std::string& world_frame) {
  const std::string frame = StripLeadingSlash(frame_id);
  return frame.empty() || frame == world_frame;
}

GraspGoal ToCoreGoal(const GraspPrimitiveGoal& g, const Pose& world_T_start) {
  GraspGoal goal;
  goal.start_pose = world_T_start;
  goal.max_finger_force_n = g.max_finger_force;
  goal.preshape =
      g.preshape == GraspPrimitiveGoal::SPHERICAL ? Preshape::kSpherical : Preshape::kCylindrical;
  goal.controller =
      g.controller == GraspPrimitiveGoal::NAIVE ? ControllerType::kNaive : ControllerType::kRobust;
  goal.approach_distance_m = g.approach_distance;
  goal.pregrasp_aperture_m = g.pregrasp_aperture;
  goal.timeout_s = g.timeout;
  return goal;
}

}  // namespace ros_io
}  // namespace robust_grasp_primitive
