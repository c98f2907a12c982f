#include "hand_model.h"
#include "ode_pose.h"

#include <algorithm>
#include <cmath>

namespace robust_grasp_primitive {
namespace sim {

namespace {

/// Link frame at the open pose: x along the link (outward), y = -hinge axis, z = pad normal.
Eigen::Matrix3d linkFrame(const Eigen::Vector3d& outward) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d hinge = outward.cross(z);
  Eigen::Matrix3d r;
  r.col(0) = outward;
  r.col(1) = -hinge;
  r.col(2) = z;
  return r;
}

constexpr double kStopFudgeFactor = 0.02;

double clamp(double v, double lo, double hi) {
  return std::min(hi, std::max(lo, v));
}

// Local (hand-frame, open pose) placement of every body, kept so place() can move the hand
// rigidly to any palm pose without re-creating joints (ODE measures hinge angles from the pose
// at attach time).
struct OpenPose {
  Eigen::Isometry3d palm, knuckle[2], proximal[kNumFingers], distal[kNumFingers];
};

OpenPose openPose(const HandGeometry& g) {
  OpenPose o;
  o.palm = Eigen::Isometry3d::Identity();
  o.palm.translation() = Eigen::Vector3d(0, 0, -0.5 * g.palm_thickness_m);
  for (int f = 0; f < kNumFingers; ++f) {
    const Eigen::Vector3d u = g.outwardDirection(f, 0.0);
    const Eigen::Vector3d j1 = g.proximalJointPosition(f, 0.0);
    const Eigen::Matrix3d r = linkFrame(u);
    o.proximal[f] = Eigen::Isometry3d::Identity();
    o.proximal[f].linear() = r;
    o.proximal[f].translation() = j1 + 0.5 * g.proximal_length_m * u;
    o.distal[f] = Eigen::Isometry3d::Identity();
    o.distal[f].linear() = r;
    o.distal[f].translation() = j1 + (g.proximal_length_m + 0.5 * g.distal_length_m) * u;
    if (f < 2) {
      const double sign = f == kF1 ? 1.0 : -1.0;
      const Eigen::Vector3d base(sign * g.spread_axis_offset_x_m, 0, 0);
      o.knuckle[f] = Eigen::Isometry3d::Identity();
      o.knuckle[f].linear() = r;
      o.knuckle[f].translation() = 0.5 * (base + j1);
    }
  }
  return o;
}

}  // namespace

double hingeAxisTorque(dJointID hinge, const dJointFeedback& fb) {
  dVector3 axis, anchor;
  dJointGetHingeAxis(hinge, axis);
  dJointGetHingeAnchor(hinge, anchor);
  dBodyID b1 = dJointGetBody(hinge, 0);
  const Eigen::Vector3d c1 = toEigen(dBodyGetPosition(b1));
  const Eigen::Vector3d moment = toEigen(fb.t1) + (c1 - toEigen(anchor)).cross(toEigen(fb.f1));
  return toEigen(axis).dot(moment);
}

double hingeHeldAtStopTorque(dJointID hinge) {
  const dReal fmax = dJointGetHingeParam(hinge, dParamFMax);
  const dReal lo = dJointGetHingeParam(hinge, dParamLoStop);
  const dReal hi = dJointGetHingeParam(hinge, dParamHiStop);
  if (!(fmax > 0) || !(lo < hi) || dJointGetHingeParam(hinge, dParamVel) != 0) return 0.0;
  // ODE's own test (dxJointLimitMotor::testRotationalLimit), on the angle the step starts from;
  // at vel 0, addLimot applies fm = fmax at the low stop, -fmax at the high stop, as -fm x axis
  // on the first body.
  const dReal angle = dJointGetHingeAngle(hinge);
  if (angle <= lo) return -fmax;
  if (angle >= hi) return fmax;
  return 0.0;
}

HandModel::HandModel(dWorldID world, dSpaceID space, const HandParams& params, double step_s)
    : params_(params), step_s_(step_s) {
  createBodies(world, space);
  place(Eigen::Isometry3d::Identity());
}

HandModel::~HandModel() {
  for (dGeomID g : geoms_)
    if (g) dGeomDestroy(g);
  for (dJointID j : spread_joint_) dJointDestroy(j);
  for (int f = 0; f < kNumFingers; ++f) {
    dJointDestroy(proximal_joint_[f]);
    dJointDestroy(distal_joint_[f]);
    dBodyDestroy(proximal_[f]);
    dBodyDestroy(distal_[f]);
  }
  for (dBodyID b : knuckle_) dBodyDestroy(b);
  dBodyDestroy(palm_);
}

void HandModel::createBodies(dWorldID world, dSpaceID space) {
  const HandGeometry& g = params_.geometry;
  const OpenPose o = openPose(g);
  dMass m;

  palm_ = dBodyCreate(world);
  dMassSetBoxTotal(&m, params_.palm_mass_kg, g.palm_size_x_m, g.palm_size_y_m, g.palm_thickness_m);
  dBodySetMass(palm_, &m);
  geoms_[0] = dCreateBox(space, g.palm_size_x_m, g.palm_size_y_m, g.palm_thickness_m);
  dGeomSetBody(geoms_[0], palm_);

  for (int f = 0; f < kNumFingers; ++f) {
    proximal_[f] = dBodyCreate(world);
    dMassSetBoxTotal(&m, params_.proximal_mass_kg, g.proximal_length_m, g.finger_width_m,
                     g.finger_thickness_m);
    dBodySetMass(proximal_[f], &m);
    geoms_[1 + 2 * f] =
        dCreateBox(space, g.proximal_length_m, g.finger_width_m, g.finger_thickness_m);
    dGeomSetBody(geoms_[1 + 2 * f], proximal_[f]);

    distal_[f] = dBodyCreate(world);
    dMassSetBoxTotal(&m, params_.distal_mass_kg, g.distal_length_m, g.finger_width_m,
                     g.finger_thickness_m);
    dBodySetMass(distal_[f], &m);
    geoms_[2 + 2 * f] =
        dCreateBox(space, g.distal_length_m, g.finger_width_m, g.finger_thickness_m);
    dGeomSetBody(geoms_[2 + 2 * f], distal_[f]);
    if (f < 2) {
      knuckle_[f] = dBodyCreate(world);
      dMassSetBoxTotal(&m, params_.knuckle_mass_kg, g.knuckle_length_m, 0.02, 0.02);
      dBodySetMass(knuckle_[f], &m);
    }
  }

  // Bodies at the open pose in the hand frame (palm frame = world for now), then the joints.
  setBodyPose(palm_, o.palm);
  for (int f = 0; f < kNumFingers; ++f) {
    setBodyPose(proximal_[f], o.proximal[f]);
    setBodyPose(distal_[f], o.distal[f]);
    if (f < 2) setBodyPose(knuckle_[f], o.knuckle[f]);
  }
  // Every hinge is attached child first, so its angle and motor velocity are positive when the
  // child turns positively about the axis (ODE measures body 1 relative to body 2).
  for (int f = 0; f < 2; ++f) {
    const double sign = f == kF1 ? 1.0 : -1.0;
    spread_joint_[f] = dJointCreateHinge(world, nullptr);
    dJointAttach(spread_joint_[f], knuckle_[f], palm_);
    dJointSetHingeAnchor(spread_joint_[f], sign * g.spread_axis_offset_x_m, 0, 0);
    dJointSetHingeAxis(spread_joint_[f], 0, 0, sign);
    dJointSetHingeParam(spread_joint_[f], dParamLoStop, g.spread_min_rad - 0.01);
    dJointSetHingeParam(spread_joint_[f], dParamHiStop, g.spread_max_rad + 0.01);
    dJointSetFeedback(spread_joint_[f], &spread_fb_[f]);
  }
  for (int f = 0; f < kNumFingers; ++f) {
    const Eigen::Vector3d u = g.outwardDirection(f, 0.0);
    const Eigen::Vector3d hinge = u.cross(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d j1 = g.proximalJointPosition(f, 0.0);
    const Eigen::Vector3d j2 = j1 + g.proximal_length_m * u;
    dBodyID parent = f < 2 ? knuckle_[f] : palm_;

    proximal_joint_[f] = dJointCreateHinge(world, nullptr);
    dJointAttach(proximal_joint_[f], proximal_[f], parent);
    dJointSetHingeAnchor(proximal_joint_[f], j1.x(), j1.y(), j1.z());
    dJointSetHingeAxis(proximal_joint_[f], hinge.x(), hinge.y(), hinge.z());
    dJointSetHingeParam(proximal_joint_[f], dParamLoStop, g.proximal_min_rad);
    dJointSetHingeParam(proximal_joint_[f], dParamHiStop, g.proximal_max_rad);
    dJointSetFeedback(proximal_joint_[f], &proximal_fb_[f]);

    distal_joint_[f] = dJointCreateHinge(world, nullptr);
    dJointAttach(distal_joint_[f], distal_[f], proximal_[f]);
    dJointSetHingeAnchor(distal_joint_[f], j2.x(), j2.y(), j2.z());
    dJointSetHingeAxis(distal_joint_[f], hinge.x(), hinge.y(), hinge.z());
    dJointSetHingeParam(distal_joint_[f], dParamLoStop, g.distal_min_rad);
    dJointSetHingeParam(distal_joint_[f], dParamHiStop, g.distal_max_rad);
    dJointSetFeedback(distal_joint_[f], &distal_fb_[f]);
  }
  // ODE over-applies a motor's force for one step when it drives a joint away from a stop it
  // rests on (its docs: dParamFudgeFactor). With the worm-gear hold torque on light links that
  // threw the fingers 20 deg in 5 ms on the first close; a small fudge factor removes it.
  for (dJointID j : {spread_joint_[0], spread_joint_[1]})
    dJointSetHingeParam(j, dParamFudgeFactor, kStopFudgeFactor);
  for (int f = 0; f < kNumFingers; ++f) {
    dJointSetHingeParam(proximal_joint_[f], dParamFudgeFactor, kStopFudgeFactor);
    dJointSetHingeParam(distal_joint_[f], dParamFudgeFactor, kStopFudgeFactor);
  }
}

void HandModel::place(const Eigen::Isometry3d& world_T_palm) {
  const OpenPose o = openPose(params_.geometry);
  setBodyPose(palm_, world_T_palm * o.palm);
  for (int f = 0; f < kNumFingers; ++f) {
    setBodyPose(proximal_[f], world_T_palm * o.proximal[f]);
    setBodyPose(distal_[f], world_T_palm * o.distal[f]);
    if (f < 2) setBodyPose(knuckle_[f], world_T_palm * o.knuckle[f]);
  }
  cmd_ = HandCommand{};
  for (int f = 0; f < kNumFingers; ++f) {
    cmd_.finger_mode[f] = HandCommand::FingerMode::kHold;
    drive_[f] = FingerDrive{};
  }
  spread_mode_ = HandCommand::SpreadMode::kHold;
  cmd_.spread_mode = spread_mode_;
  spread_setpoint_rad_ = 0.0;
  spread_setpoint_velocity_ = 0.0;
  for (auto* fbs : {&spread_fb_[0], &spread_fb_[1]}) *fbs = dJointFeedback{};
  for (int f = 0; f < kNumFingers; ++f) {
    proximal_fb_[f] = dJointFeedback{};
    distal_fb_[f] = dJointFeedback{};
  }
}

void HandModel::setCommand(const HandCommand& cmd) {
  for (int f = 0; f < kNumFingers; ++f) {
    const bool changed = cmd.finger_mode[f] != cmd_.finger_mode[f] ||
                         cmd.finger_position_rad[f] != cmd_.finger_position_rad[f] ||
                         cmd.finger_velocity_rad_s[f] != cmd_.finger_velocity_rad_s[f] ||
                         cmd.finger_torque_limit_nm[f] != cmd_.finger_torque_limit_nm[f];
    // A new motion command restarts a stopped motor, as the hand's firmware does.
    if (changed) {
      drive_[f].stalled = false;
      drive_[f].stall_timer_s = 0.0;
    }
  }
  if (cmd.spread_mode != spread_mode_ && cmd.spread_mode == HandCommand::SpreadMode::kHold)
    spread_setpoint_rad_ = spreadRad();
  spread_mode_ = cmd.spread_mode;
  cmd_ = cmd;
}

void HandModel::servo(dJointID j, double angle_rad, double target_rad, double feedforward_rad_s,
                      double max_speed_rad_s, double gain_1_s, double max_torque_nm) {
  const double v = clamp(gain_1_s * (target_rad - angle_rad) + feedforward_rad_s, -max_speed_rad_s,
                         max_speed_rad_s);
  dJointSetHingeParam(j, dParamVel, v);
  dJointSetHingeParam(j, dParamFMax, max_torque_nm);
}

double HandModel::torqueLimitNm(int f) const {
  // 0 in the command means the hardware maximum; more is clamped to it.
  return cmd_.finger_torque_limit_nm[f] > 0.0
             ? std::min(cmd_.finger_torque_limit_nm[f], params_.finger_max_torque_nm)
             : params_.finger_max_torque_nm;
}

double HandModel::commandedTargetRad(int f) const {
  const HandGeometry& g = params_.geometry;
  const double target =
      cmd_.finger_mode[f] == HandCommand::FingerMode::kVelocity
          ? (cmd_.finger_velocity_rad_s[f] >= 0.0 ? g.proximal_max_rad : g.proximal_min_rad)
          : cmd_.finger_position_rad[f];
  return clamp(target, g.proximal_min_rad, g.proximal_max_rad);
}

double HandModel::brokenAwayDistalTargetRad(int f, double target_rad) const {
  // After breakaway the remaining motor travel drives the distal link alone, through its own
  // gear (125:93.75), from where the coupling had left it.
  const HandGeometry& g = params_.geometry;
  const double lock = drive_[f].proximal_lock_rad;
  return clamp(
      g.distal_coupling_ratio * lock + std::max(0.0, target_rad - lock) * params_.distal_gear_ratio,
      g.distal_min_rad, g.distal_max_rad);
}

void HandModel::fingerPreStep(int f) {
  const HandGeometry& g = params_.geometry;
  FingerDrive& d = drive_[f];
  const double qp = proximalRad(f);
  const double qd = distalRad(f);
  const double hold = params_.finger_hold_torque_nm;
  const double torque_limit = torqueLimitNm(f);
  double speed = params_.finger_max_velocity_rad_s;
  double target = qp;
  bool moving = false;
  switch (cmd_.finger_mode[f]) {
    case HandCommand::FingerMode::kHold:
      break;
    case HandCommand::FingerMode::kPosition:
      target = commandedTargetRad(f);
      if (cmd_.finger_velocity_rad_s[f] > 0.0)
        speed = std::min(speed, cmd_.finger_velocity_rad_s[f]);
      moving = true;
      break;
    case HandCommand::FingerMode::kVelocity: {
      const double v = cmd_.finger_velocity_rad_s[f];
      target = commandedTargetRad(f);
      speed = std::min(speed, std::abs(v));
      moving = std::abs(v) > 0.0;
      break;
    }
  }
  // Opening past the lock point re-engages the TorqueSwitch (the distal link opens first in
  // the real drive; re-engaging at once keeps the joints consistent).
  if (d.breakaway && target < d.proximal_lock_rad - 1e-3) d.breakaway = false;

  const double coupling = g.distal_coupling_ratio;
  // Worm gears are not backdrivable: while the motor closes a joint, a load cannot push the
  // joint open (it can only stall it). Modelled as a ratchet: the joint's lower stop follows
  // the angle while it closes. Opening commands release it.
  const bool closing = moving && target > qp + 1e-3 && !d.stalled;
  constexpr double kRatchetSlack = 0.002;  // rad: gear backlash
  if (closing && !d.breakaway) {
    d.proximal_ratchet_rad = std::max(d.proximal_ratchet_rad, qp - kRatchetSlack);
  } else {
    d.proximal_ratchet_rad = g.proximal_min_rad;
  }
  if (closing && d.breakaway) {
    d.distal_ratchet_rad = std::max(d.distal_ratchet_rad, qd - kRatchetSlack);
  } else {
    d.distal_ratchet_rad = g.distal_min_rad;
  }
  dJointSetHingeParam(proximal_joint_[f], dParamLoStop, d.proximal_ratchet_rad);
  dJointSetHingeParam(distal_joint_[f], dParamLoStop, d.distal_ratchet_rad);
  if (!moving || d.stalled) {
    d.velocity_cmd_rad_s = 0.0;
    // The worm gears are not backdrivable: a stopped motor holds both joints where they are.
    servo(proximal_joint_[f], qp, qp, 0.0, speed, 0.0, hold);
    servo(distal_joint_[f], qd, qd, 0.0, speed, 0.0, hold);
    return;
  }
  // The motor accelerates at a bounded rate (rotor and gear inertia), so starting a motion
  // does not read as a load spike on the TorqueSwitch.
  auto ramp = [&](double desired) {
    const double dv = params_.finger_max_acceleration_rad_s2 * step_s_;
    d.velocity_cmd_rad_s = clamp(desired, d.velocity_cmd_rad_s - dv, d.velocity_cmd_rad_s + dv);
    return d.velocity_cmd_rad_s;
  };
  if (!d.breakaway) {
    const double v = ramp(clamp(params_.finger_position_gain_1_s * (target - qp), -speed, speed));
    servo(proximal_joint_[f], qp, qp, v, speed, 0.0, torque_limit);
    // Engaged clutch: the distal link is geared to the proximal one (rigid within the motor's
    // hold torque), so a load on the fingertip also loads the proximal drive.
    servo(distal_joint_[f], qd, coupling * qp, coupling * v, 4.0 * speed,
          params_.finger_position_gain_1_s * 2.0, hold);
  } else {
    const double ratio = params_.distal_gear_ratio;
    const double distal_target = brokenAwayDistalTargetRad(f, target);
    servo(proximal_joint_[f], qp, d.proximal_lock_rad, 0.0, speed, params_.finger_position_gain_1_s,
          hold);
    servo(distal_joint_[f], qd, distal_target, 0.0, speed * ratio, params_.finger_position_gain_1_s,
          torque_limit / ratio);
  }
}

void HandModel::fingerPostStep(int f) {
  FingerDrive& d = drive_[f];
  d.proximal_load_nm = hingeAxisTorque(proximal_joint_[f], proximal_fb_[f]);
  d.distal_load_nm = hingeAxisTorque(distal_joint_[f], distal_fb_[f]);
  if (d.stalled) return;
  const auto mode = cmd_.finger_mode[f];
  if (mode == HandCommand::FingerMode::kHold) return;
  const double target = commandedTargetRad(f);
  const double torque_limit = torqueLimitNm(f);
  const double qp = proximalRad(f);
  const double closing_error = target - (d.breakaway ? d.proximal_lock_rad : qp);
  const double tol = 1.0 * M_PI / 180.0;

  // TorqueSwitch: the proximal link is stopped by contact while the motor still drives it.
  // The clutch sits on the motor side of the worm: only the motor's own torque (at most its
  // limit) can slip it. A load held by the worm gear (the ratchet) does not.
  if (!d.breakaway && closing_error > tol &&
      std::min(d.proximal_load_nm, torque_limit) >= params_.torqueswitch_breakaway_nm &&
      std::abs(proximalVelocityRadS(f)) < params_.stall_velocity_rad_s * 4.0) {
    d.breakaway_timer_s += step_s_;
    if (d.breakaway_timer_s >= params_.torqueswitch_time_s) {
      d.breakaway = true;
      d.proximal_lock_rad = qp;
      d.stall_timer_s = 0.0;
      d.velocity_cmd_rad_s = 0.0;
    }
    return;
  }
  d.breakaway_timer_s = 0.0;
  // Stall: the driven joint stopped short of its target under (nearly) full motor torque.
  const bool distal_driven = d.breakaway;
  const double joint_speed =
      std::abs(distal_driven ? distalVelocityRadS(f) : proximalVelocityRadS(f));
  const double load =
      distal_driven ? d.distal_load_nm * params_.distal_gear_ratio : d.proximal_load_nm;
  double remaining = std::abs(closing_error);
  if (distal_driven) remaining = std::abs(brokenAwayDistalTargetRad(f, target) - distalRad(f));
  if (remaining > tol && joint_speed < params_.stall_velocity_rad_s &&
      std::abs(load) >= 0.9 * torque_limit) {
    d.stall_timer_s += step_s_;
    if (d.stall_timer_s >= params_.stall_time_s) d.stalled = true;
  } else {
    d.stall_timer_s = 0.0;
  }
}

void HandModel::preStep() {
  for (int f = 0; f < kNumFingers; ++f) {
    fingerPreStep(f);
    drive_[f].distal_held_at_stop_nm = hingeHeldAtStopTorque(distal_joint_[f]);
  }
  spreadPreStep();
}

void HandModel::postStep() {
  for (int f = 0; f < kNumFingers; ++f) fingerPostStep(f);
}

void HandModel::spreadPreStep() {
  const HandGeometry& g = params_.geometry;
  if (spread_mode_ == HandCommand::SpreadMode::kFree) {
    // Free spread: the gear train is backdrivable. Each knuckle joint is left to the contact
    // loads, with Coulomb friction (a motor holding zero speed up to the friction torque),
    // viscous damping, and a stiff spring between the two angles for the F1/F2 spread gear.
    const double a0 = dJointGetHingeAngle(spread_joint_[0]);
    const double a1 = dJointGetHingeAngle(spread_joint_[1]);
    const double w0 = dJointGetHingeAngleRate(spread_joint_[0]);
    const double w1 = dJointGetHingeAngleRate(spread_joint_[1]);
    const double coupling = params_.spread_gear_stiffness_nm_rad * (a1 - a0) +
                            params_.spread_gear_damping_nm_s_rad * (w1 - w0);
    const double b = params_.spread_free_damping_nm_s;
    for (int f = 0; f < 2; ++f) {
      dJointSetHingeParam(spread_joint_[f], dParamVel, 0.0);
      dJointSetHingeParam(spread_joint_[f], dParamFMax, params_.spread_free_friction_nm);
    }
    dJointAddHingeTorque(spread_joint_[0], coupling - b * w0);
    dJointAddHingeTorque(spread_joint_[1], -coupling - b * w1);
    spread_setpoint_rad_ = 0.5 * (a0 + a1);
    spread_setpoint_velocity_ = 0.0;
    return;
  }
  if (spread_mode_ == HandCommand::SpreadMode::kPosition) {
    const double target = clamp(cmd_.spread_position_rad, g.spread_min_rad, g.spread_max_rad);
    const double max_step = params_.spread_max_velocity_rad_s * step_s_;
    const double delta = clamp(target - spread_setpoint_rad_, -max_step, max_step);
    spread_setpoint_rad_ += delta;
    spread_setpoint_velocity_ = delta / step_s_;
  } else {
    spread_setpoint_velocity_ = 0.0;
  }
  for (int f = 0; f < 2; ++f) {
    const double angle = dJointGetHingeAngle(spread_joint_[f]);
    servo(spread_joint_[f], angle, spread_setpoint_rad_, spread_setpoint_velocity_,
          params_.spread_max_velocity_rad_s * 2.0, params_.spread_position_gain_1_s,
          params_.spread_max_torque_nm);
  }
}

int HandModel::distalFingerOfGeom(dGeomID geom) const {
  for (int f = 0; f < kNumFingers; ++f)
    if (geoms_[2 + 2 * f] == geom) return f;
  return -1;
}

bool HandModel::isHandGeom(dGeomID geom) const {
  return std::find(geoms_.begin(), geoms_.end(), geom) != geoms_.end();
}

double HandModel::totalMassKg() const {
  return params_.palm_mass_kg + 2 * params_.knuckle_mass_kg +
         kNumFingers * (params_.proximal_mass_kg + params_.distal_mass_kg);
}

double HandModel::spreadRad() const {
  return 0.5 * (dJointGetHingeAngle(spread_joint_[0]) + dJointGetHingeAngle(spread_joint_[1]));
}
double HandModel::spreadVelocityRadS() const {
  return 0.5 *
         (dJointGetHingeAngleRate(spread_joint_[0]) + dJointGetHingeAngleRate(spread_joint_[1]));
}
double HandModel::proximalRad(int f) const {
  return dJointGetHingeAngle(proximal_joint_[f]);
}
double HandModel::distalRad(int f) const {
  return dJointGetHingeAngle(distal_joint_[f]);
}
double HandModel::proximalVelocityRadS(int f) const {
  return dJointGetHingeAngleRate(proximal_joint_[f]);
}
double HandModel::distalVelocityRadS(int f) const {
  return dJointGetHingeAngleRate(distal_joint_[f]);
}
Eigen::Isometry3d HandModel::distalLinkPose(int f) const {
  return bodyPose(distal_[f]);
}

}  // namespace sim
}  // namespace robust_grasp_primitive
