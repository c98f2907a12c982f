// The naive baseline of Felip & Morales 2009, Sec. III: open to a given aperture, move a given
// distance along the approach axis, close, lift, hold. No corrections, no reflexes. It exists to
// be compared with the robust controller on the same trials.
//
// Core layer: standard library + Eigen; time is passed in. Reads only SensorInputs and its own
// commanded palm poses.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "robust_grasp_primitive/core/grasp_controller.h"
#include "robust_grasp_primitive/core/hand_geometry.h"
#include "robust_grasp_primitive/core/motion.h"

namespace robust_grasp_primitive {

/// Every threshold and speed of the naive controller. SI units; frames as named.
struct NaiveConfig {
  /// The hand's fingertip force limit (N): goals asking for more are refused.
  double hand_max_fingertip_force_n = 15.0;
  /// Longest approach a goal may ask for (m): longer ones are almost surely a unit mistake.
  double max_approach_distance_m = 0.5;

  /// Palm move to the start pose (only used when a previous goal left a known commanded pose).
  double move_linear_speed_m_s = 0.10;
  double move_angular_speed_rad_s = 0.5;
  /// Approach along hand +Z: slow, since the naive controller does not watch for contact.
  double approach_speed_m_s = 0.05;
  /// Lift along world +Z.
  double lift_height_m = 0.15;
  double lift_speed_m_s = 0.05;
  /// Preempt: back off along hand -Z.
  double retreat_distance_m = 0.02;
  double retreat_speed_m_s = 0.05;

  /// Finger speed limit while preshaping (rad/s, proximal); 0 = the hand's maximum.
  double preshape_finger_speed_rad_s = 0.0;
  /// Preshape is reached when every proximal joint is this close to its target...
  double preshape_tolerance_rad = 1.5 * M_PI / 180.0;
  /// ...and at least this long after the start (lets the arm settle at the start pose).
  double preshape_min_time_s = 0.3;
  double preshape_timeout_s = 5.0;

  /// Tare, once preshaped at the start pose and before the approach, with nothing touching
  /// the hand: wait settle_time_s for the wrist to stop ringing (the arm/sensor compliance
  /// rings at about 20 Hz), then average the wrist F/T and the strain gauges for tare_time_s.
  /// Taring in free air matters: after the blind approach the hand may be pressing on the
  /// object or the table, and a tare taken then would read as a weight once lifted.
  double settle_time_s = 0.15;
  double tare_time_s = 0.1;
  /// Closing target (rad): fully closed, so that only the torque limit stops a finger.
  double close_target_rad = 140.0 * M_PI / 180.0;
  /// A finger counts as stopped when both joints turn slower than stop_velocity_rad_s for
  /// stop_time_s (or the hand reports it stalled, or it reached the target); not before
  /// close_min_time_s, when the fingers have not yet picked up speed.
  double stop_velocity_rad_s = 0.05;
  double stop_time_s = 0.1;
  double close_min_time_s = 0.2;
  /// Naive: when the fingers have not all stopped by then, lift anyway.
  double close_timeout_s = 3.0;

  /// After the lift, hold this long; the weight is read over the last weight_window_s of it.
  double hold_time_s = 1.0;
  double weight_window_s = 0.25;
  /// The object counts as lifted when the wrist carries this much more along world -Z (N)
  /// than before closing. 0.3 N = 10 sigma of the F/T noise averaged over the window.
  double min_lifted_weight_n = 0.3;

  /// Lever of the strain torque (fraction of distal_length_m from the distal joint) when the
  /// pad's tactile cells see nothing, e.g. a contact at the very end of the finger, off the
  /// cell grid. Then the force estimate is only as good as this guess.
  double untouched_lever_frac = 0.5;

  /// Whole-grasp timeout when the goal gives none (s).
  double default_timeout_s = 60.0;
  /// No wrist or hand sample for this long -> SENSOR_FAULT.
  double sensor_timeout_s = 0.5;

  /// Empty when valid, else one line naming the field and why.
  std::string validate() const;
};

class NaiveController : public GraspController {
 public:
  enum class Phase { kIdle, kPreshape, kApproach, kClose, kLift, kHold, kDone };
  static const char* toString(Phase p);

  /// Throws std::invalid_argument when config.validate() fails.
  explicit NaiveController(const NaiveConfig& config = NaiveConfig{},
                           const HandGeometry& geometry = HandGeometry{});

  std::string start(const GraspGoal& goal, double time_s) override;
  ControllerOutput step(const SensorInputs& in, double time_s) override;
  ControllerOutput preempt(double time_s) override;
  const GraspStatus& status() const override { return status_; }

  Phase phase() const { return phase_; }
  const NaiveConfig& config() const { return config_; }
  /// What start() would say about `goal` (empty when acceptable).
  std::string validateGoal(const GraspGoal& goal) const;

 private:
  /// Switches to `p` at `time_s`, putting the phase's entry commands into `out`.
  void enter(Phase p, double time_s, ControllerOutput& out);
  /// Ends the goal with `outcome`; `hold_hand` also stops the fingers where they are.
  void finish(Outcome outcome, const std::string& message, ControllerOutput& out, bool hold_hand);
  /// True while the samples go into the tare (end of the preshape, hand still).
  bool taring(double time_s) const;
  /// Takes in the new samples: tares, stop timers, force estimates.
  void absorb(const SensorInputs& in, double time_s);
  HandCommand fingerCommand(double target_rad, double speed_rad_s) const;
  HandCommand holdFingers() const;
  WristCommand wristCommand(const Pose& setpoint, double time_s) const;
  /// Puts `cmd` into `out` and keeps the peak commanded fingertip force up to date.
  void emitHand(const HandCommand& cmd, ControllerOutput& out);
  /// Strain-gauge force estimate per finger (N), from the tared torque and the contact lever.
  void updateFingertipForces();
  /// World Z component (N) of an F/T force, rotated with the commanded palm orientation.
  double worldForceZ(const Wrench& w) const;

  NaiveConfig config_;
  HandGeometry geometry_;
  GraspGoal goal_;
  GraspStatus status_;
  Phase phase_ = Phase::kIdle;
  ControllerOutput pending_;  ///< commands of start(), sent with the first step()

  double start_s_ = 0.0;
  double phase_start_s_ = 0.0;
  double timeout_s_ = 0.0;
  /// Per finger: the proximal limit giving its share of the goal's fingertip force.
  std::array<double, kNumFingers> torque_limit_nm_{};
  double preshape_rad_ = 0.0;
  std::optional<double> preshape_reached_s_;  ///< when the preshape was reached (tare start)

  PalmMotion motion_;
  Pose setpoint_;                       ///< the palm pose last commanded (world <- palm)
  std::optional<Pose> last_commanded_;  ///< survives across goals: where the arm was sent
  double arm_linear_speed_m_s_ = 0.5;
  double arm_angular_speed_rad_s_ = 1.5;

  std::optional<HandStateSample> hand_;
  std::optional<TactileFrame> tactile_;
  std::optional<WristFtSample> wrist_;
  double last_hand_s_ = 0.0;
  double last_wrist_s_ = 0.0;
  std::array<double, kNumFingers> stop_timer_s_{};

  // Tares: F/T (sensor frame and world Z) and strain gauges, averaged before closing.
  bool strain_tared_ = false;
  Wrench ft_tare_;
  double ft_tare_world_z_n_ = 0.0;
  std::array<double, kNumFingers> strain_tare_nm_{};
  Wrench ft_sum_;
  double ft_sum_world_z_n_ = 0.0;
  int ft_count_ = 0;
  std::array<double, kNumFingers> strain_sum_nm_{};
  int strain_count_ = 0;
  double weight_sum_n_ = 0.0;
  int weight_count_ = 0;
};

}  // namespace robust_grasp_primitive
