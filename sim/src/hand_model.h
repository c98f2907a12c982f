// The BH8-280-like hand as ODE bodies and joints, with its motor, TorqueSwitch and spread
// models. Internal to the sim library.
#pragma once

#include <array>
#include <vector>

#include <ode/ode.h>
#include <Eigen/Geometry>

#include "robust_grasp_primitive/core/types.h"
#include "robust_grasp_primitive/sim/sim_params.h"

namespace robust_grasp_primitive {
namespace sim {

/// Torque that a hinge applies to its second body about its own axis (N m), from the joint
/// feedback of the last step. Positive along the hinge axis.
double hingeAxisTorque(dJointID hinge, const dJointFeedback& fb);
/// A hinge held still (motor velocity 0) that rests on one of its stops: the torque about its
/// axis that ODE will apply to its first body in the next step beside the joint's constraint
/// rows, so outside its feedback. ODE (dxJointLimitMotor::addLimot) pushes such a joint with
/// the motor's full FMax into the stop, and the stop's row pushes back. 0 when the hinge is
/// off its stops, moving or not powered. Call after setting its parameters for the step.
double hingeHeldAtStopTorque(dJointID hinge);

class HandModel {
 public:
  /// `weld`: weld the hand while nothing in it can move (PhysicsParams::weld_still_hand).
  HandModel(dWorldID world, dSpaceID space, const HandParams& params, double step_s,
            bool weld = true);
  ~HandModel();
  HandModel(const HandModel&) = delete;
  HandModel& operator=(const HandModel&) = delete;

  /// Puts the hand open (all joints 0, spread 0), still, at world_T_palm; clears drive state.
  void place(const Eigen::Isometry3d& world_T_palm);
  /// Clamped to the hardware limits by the caller (SimWorld::setHandCommand).
  void setCommand(const HandCommand& cmd);
  /// Sets the ODE motors for the coming step from the command and the drive state.
  void preStep();
  /// Reads the joint loads of the step just taken: stall, breakaway, free spread motion.
  void postStep();

  dBodyID palmBody() const { return palm_; }
  /// Adds a force (world frame, N) at a world point to a finger link for the next step.
  void addLinkForce(int finger, bool distal, const Eigen::Vector3d& force,
                    const Eigen::Vector3d& point);
  /// The contacts of the coming step: beginContacts() before the collision pass, then
  /// contactAdded() for each contact joint on a hand geom, with the feedback ODE fills in during
  /// the step (null when the world has none left).
  void beginContacts() { weld_contacts_.clear(); }
  void contactAdded(dGeomID hand_geom, bool hand_is_body1, const dJointFeedback* fb,
                    const dContactGeom& cg);
  /// True while the links ride on the palm body (see weld()).
  bool welded() const { return welded_; }
  bool isPalmGeom(dGeomID geom) const { return geom == geoms_[0]; }
  dBodyID linkBody(int f, bool distal) const { return distal ? distal_[f] : proximal_[f]; }
  /// Finger index whose distal link owns `geom`, or -1.
  int distalFingerOfGeom(dGeomID geom) const;
  bool isHandGeom(dGeomID geom) const;
  double totalMassKg() const;

  // True joint state (the sensor models add noise and quantisation).
  double spreadRad() const;
  double spreadVelocityRadS() const;
  bool spreadDriven() const { return spread_mode_ != HandCommand::SpreadMode::kFree; }
  double proximalRad(int f) const;
  double distalRad(int f) const;
  double proximalVelocityRadS(int f) const;
  double distalVelocityRadS(int f) const;
  /// Torque about the distal joint carried by the finger, as its strain gauge sees it: what the joint's constraint rows
  /// carried (feedback), except the push of a held joint into its stop, which ODE applies
  /// beside them (hingeHeldAtStopTorque): a worm gear at rest presses nothing. From the
  /// feedback alone, a finger held on its open stop after a reset read +20 N m (the hold
  /// torque): the naive controller tared on that, and its fingertip force read about 690 N in
  /// the preshape. A motor driving the link into a stop is read, as a real gauge would. The
  /// drive's own stall logic keeps using the feedback (distal_load_nm).
  double distalJointTorqueNm(int f) const {
    return drive_[f].distal_load_nm + drive_[f].distal_held_at_stop_nm;
  }
  double proximalJointTorqueNm(int f) const { return drive_[f].proximal_load_nm; }
  bool breakaway(int f) const { return drive_[f].breakaway; }
  bool stalled(int f) const { return drive_[f].stalled; }
  /// World pose of a finger's distal link body (x along the link toward the tip, z = pad normal).
  Eigen::Isometry3d distalLinkPose(int f) const;
  const HandParams& params() const { return params_; }

 private:
  struct FingerDrive {
    bool breakaway = false;
    double proximal_lock_rad = 0.0;
    bool stalled = false;
    double stall_timer_s = 0.0;
    double proximal_load_nm = 0.0;
    double distal_load_nm = 0.0;
    double distal_held_at_stop_nm = 0.0;  // hingeHeldAtStopTorque of this step
    double breakaway_timer_s = 0.0;
    double velocity_cmd_rad_s = 0.0;    // acceleration-limited motor speed (proximal units)
    double proximal_ratchet_rad = 0.0;  // lowest angle the worm gear lets the joint back to
    double distal_ratchet_rad = 0.0;
  };

  void createBodies(dWorldID world, dSpaceID space);
  /// The command's torque limit at the proximal joint, within the hardware's (N m).
  double torqueLimitNm(int f) const;
  /// Where the command drives the proximal joint (position, or the end a velocity runs to).
  double commandedTargetRad(int f) const;
  /// Distal setpoint once the TorqueSwitch has broken away, for a motor target (rad).
  double brokenAwayDistalTargetRad(int f, double target_rad) const;
  void fingerPreStep(int f);
  void fingerPostStep(int f);
  void spreadPreStep();
  /// Position-servo a hinge toward `target_rad` with a speed bound and a torque bound.
  void servo(dJointID j, double angle_rad, double target_rad, double feedforward_rad_s,
             double max_speed_rad_s, double gain_1_s, double max_torque_nm);

  // Welding. While nothing in the hand can move (every finger held or stalled, every joint
  // still, no load near what its motor or the spread yields to), the links ride on the palm
  // body as geometry and the eight hinges leave ODE's LCP, which is most of a step's cost with
  // the hand closed on an object (docs/sim_parameters.md). The worm gears hold such a hand
  // rigid anyway. Any new command, or a load the hand would yield to, undoes it.
  struct WeldLink {
    dBodyID body = nullptr;
    dGeomID geom = nullptr;  ///< null for a knuckle
    Eigen::Isometry3d palm_T_body = Eigen::Isometry3d::Identity();
    double mass_kg = 0.0;
  };
  struct WeldAxis {
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(), anchor = Eigen::Vector3d::Zero();  // palm
  };
  struct WeldContact {
    int link;  ///< 2 * finger + (distal ? 1 : 0)
    bool hand_is_body1;
    const dJointFeedback* fb;
    Eigen::Vector3d point;
  };
  struct WeldForce {
    int link;
    Eigen::Vector3d force, point;
  };
  /// What holds a still finger where it is: nothing (it may move), its worm gear (motor held,
  /// stalled or at its target), a joint stop it is driven into, or a load its motor cannot
  /// move.
  enum class WeldHold { kNone, kGear, kStop, kLoad };
  WeldHold weldHold(int f) const;
  bool weldable() const;
  void weld();
  void unweld();
  void setJointsEnabled(bool enabled);
  /// The palm body's mass as a box of the palm's size; `gravity`: ODE applies its weight.
  void setPalmMass(double mass_kg, bool gravity);
  /// Loads of the step just taken from its contacts and the links' weight, while welded.
  void readWeldedLoads();
  WeldAxis axisInPalm(dJointID hinge) const;
  bool weld_enabled_ = true;
  bool welded_ = false;
  bool unweld_requested_ = false;
  int still_steps_ = 0;
  std::array<WeldLink, 2 + 2 * kNumFingers> weld_links_{};
  std::array<WeldAxis, kNumFingers> weld_proximal_axis_{}, weld_distal_axis_{};
  std::array<WeldAxis, 2> weld_spread_axis_{};
  std::array<WeldHold, kNumFingers> weld_hold_{};
  double weld_spread_rad_ = 0.0;
  std::array<double, kNumFingers> weld_qp_{}, weld_qd_{};
  std::vector<WeldContact> weld_contacts_;
  std::vector<WeldForce> weld_forces_;

  HandParams params_;
  double step_s_;
  dBodyID palm_ = nullptr;
  std::array<dBodyID, 2> knuckle_{};  // F1, F2 spread links (no geometry)
  std::array<dBodyID, kNumFingers> proximal_{};
  std::array<dBodyID, kNumFingers> distal_{};
  std::array<dGeomID, 1 + 2 * kNumFingers> geoms_{};
  std::array<dJointID, 2> spread_joint_{};
  std::array<dJointID, kNumFingers> proximal_joint_{};
  std::array<dJointID, kNumFingers> distal_joint_{};
  std::array<dJointFeedback, 2> spread_fb_{};
  std::array<dJointFeedback, kNumFingers> proximal_fb_{};
  std::array<dJointFeedback, kNumFingers> distal_fb_{};

  HandCommand cmd_;
  std::array<FingerDrive, kNumFingers> drive_{};
  HandCommand::SpreadMode spread_mode_ = HandCommand::SpreadMode::kHold;
  double spread_setpoint_rad_ = 0.0;  // where the spread servo holds the knuckles
  double spread_setpoint_velocity_ = 0.0;
};

}  // namespace sim
}  // namespace robust_grasp_primitive
