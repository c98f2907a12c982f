// The grasp-primitive action server: runs the core controllers (RobustController,
// NaiveController) on the bridge's topics behind actionlib's SimpleActionServer.
//
// Threading: everything (sensor callbacks, the action server's goal/preempt callbacks, the
// watchdog timer) runs in the one callback queue of the node handle passed in, spun by one
// thread (ros::spin in grasp_primitive_node); no locks. tf2's listener has its own thread.
//
// Time: the controller is ticked on every wrist/wrench message (1 kHz) with the message's
// stamp (sim time, what /clock carries), and with the joint states and tactile frames that
// arrived since the previous tick. A sample stamped before the newest one of its stream is
// dropped (late or reordered). The simulator being RESET (sim time restarts at 0) is taken from
// /clock going back (or a stamp more than 20 s behind; ros/sim_time_order.h) and resets the
// server's stream bookkeeping. An accepted goal starts at the next
// tick, at the sim time of the tick before it (0 after a reset), as grasp_bench starts its
// controller at the time of the last state before the first step.
//
// Names (relative to the node handle; remappable):
//   action     grasp_primitive (robust_grasp_primitive/GraspPrimitive)
//   subscribes wrist/wrench, hand/joint_states, hand/status (merged into the joint state of
//              the same stamp; absent: the flags JointState lacks keep their defaults, with
//              one warning), hand/tactile, hand/sensors_ok (latched), /clock (resets)
//   publishes  hand/command (HandCommandStamped), wrist/command (WristCommandStamped)
//   tf2        ~world_frame <- goal frame, ~world_frame <- ~palm_frame
#pragma once

#include <memory>
#include <string>

#include <ros/node_handle.h>

#include "robust_grasp_primitive/GraspPrimitiveAction.h"
#include "robust_grasp_primitive/core/grasp_controller.h"
#include "robust_grasp_primitive/core/naive_controller.h"
#include "robust_grasp_primitive/core/robust_controller.h"
#include "robust_grasp_primitive/ros/goal_validation.h"

namespace robust_grasp_primitive {
namespace ros_io {

constexpr const char* kGraspActionName = "grasp_primitive";

/// Options of the server itself (the controllers' thresholds are in RobustConfig/NaiveConfig).
struct GraspServerOptions {
  std::string world_frame = "world";  ///< frame of wrist/command and of the controller's poses
  std::string palm_frame = "palm";    ///< hand frame; world <- palm seeds the palm motion
  std::string wrist_ft_frame = "wrist_ft_sensor";  ///< frame of the feedback wrench
  /// Feedback at this rate of sim time, besides every phase change.
  double feedback_rate_hz = 10.0;
  /// No wrist/wrench for this long (wall time) while a goal runs -> SENSOR_FAULT. In sim time
  /// the controllers watch their streams themselves (RobustConfig::wrist_stale_s, 3 periods);
  /// this catches a stream that stopped altogether, when no tick comes to notice it.
  double wrist_timeout_s = 0.1;
  /// Answer every tick (every wrist/wrench) exactly once: the controller's hand command if it
  /// has one and a wrist command (its own, else the last one re-sent, HOLD before any), both
  /// stamped with the tick's sim time and marked as one batch (lockstep_answer), so that
  /// grasp_sim --lockstep never waits out its time-out and applies them at a fixed step.
  bool lockstep_answer = true;
  /// Sim time between lockstep waits, as grasp_sim --lockstep-period: with lockstep_answer, the
  /// ticks at multiples of it get the full answer; the others send only what the controller
  /// produced (the sim applies it at the next wait). 0.001 (every tick) is right for any sim
  /// period, only with more messages than needed at a longer one.
  double lockstep_period_s = 0.001;
  /// Nominal rates (Hz, sim time) of hand/joint_states and hand/tactile: a tick waits while
  /// either stream is more than stream_wait_periods of its periods behind the wrench being
  /// ticked.
  double hand_rate_hz = 200.0;
  double tactile_rate_hz = 50.0;
  /// 1.5 tolerates jitter; 1.0 makes every tick see exactly the samples stamped at or before
  /// it (streams exactly periodic in sim time, as grasp_sim's: the lockstep launch files use
  /// it, so that a trial does not depend on which topic's message arrived first).
  double stream_wait_periods = 1.5;
  /// A hung wrist driver goes on publishing its last sample, old stamp and all, at its rate.
  /// The node's clock is the wrench stamp, so it stops with it and the controllers' own stream
  /// watch (in that clock) cannot fire. So the node counts the wrenches in a row that repeat the
  /// newest stamp (each is one period of the stream). When there are more than this many, a
  /// running goal ends SENSOR_FAULT with the hand and arm held. The default 3 matches
  /// RobustConfig::wrist_stale_s at 1 kHz: the fault comes with the 4th repeat, 3 periods after
  /// the freeze, as in-process. Must be >= 1: a single repeat is a duplicate, not a hang.
  int wrist_frozen_periods = 3;

  /// Empty when usable, else "field: why".
  std::string validate() const;
};

/// Every ~ parameter: ~world_frame ..., ~robust/<RobustConfig field>, ~naive/<NaiveConfig
/// field>. Absent ones keep their defaults. Throws std::invalid_argument naming the parameter
/// for a wrong type, an unknown key under ~robust or ~naive, or a config that fails validate().
struct GraspServerConfig {
  GraspServerOptions server;
  RobustConfig robust;
  NaiveConfig naive;
};
GraspServerConfig LoadGraspServerConfig(const ros::NodeHandle& private_nh);
/// The values in force, as YAML (the layout of config/grasp_primitive.yaml).
std::string DescribeGraspServerConfig(const GraspServerConfig& config);

class GraspPrimitiveServer {
 public:
  /// Subscribes, advertises and starts the action server (auto_start false, then start()).
  GraspPrimitiveServer(const ros::NodeHandle& nh, const GraspServerConfig& config);
  ~GraspPrimitiveServer();
  GraspPrimitiveServer(const GraspPrimitiveServer&) = delete;
  GraspPrimitiveServer& operator=(const GraspPrimitiveServer&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ros_io
}  // namespace robust_grasp_primitive
