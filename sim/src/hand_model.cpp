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
/// Steps every joint must stay still (and every motor hold) before the hand is welded.
constexpr int kStillStepsToWeld = 20;
/// Joint speed below which a joint counts as still (rad/s).
constexpr double kStillSpeedRadS = 1e-3;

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

HandModel::HandModel(dWorldID world, dSpaceID space, const HandParams& params, double step_s,
                     bool weld)
    : weld_enabled_(weld), params_(params), step_s_(step_s) {
  createBodies(world, space);
  // The links a weld puts on the palm body: knuckles (no geometry), then each finger's
  // proximal and distal link.
  for (int k = 0; k < 2; ++k)
    weld_links_[k] = WeldLink{knuckle_[k], nullptr, Eigen::Isometry3d::Identity(),
                              params_.knuckle_mass_kg};
  for (int f = 0; f < kNumFingers; ++f) {
    weld_links_[2 + 2 * f] = WeldLink{proximal_[f], geoms_[1 + 2 * f],
                                      Eigen::Isometry3d::Identity(), params_.proximal_mass_kg};
    weld_links_[3 + 2 * f] = WeldLink{distal_[f], geoms_[2 + 2 * f],
                                      Eigen::Isometry3d::Identity(), params_.distal_mass_kg};
  }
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
  if (welded_) unweld();
  still_steps_ = 0;
  weld_contacts_.clear();
  weld_forces_.clear();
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
  const bool same = cmd.finger_mode == cmd_.finger_mode &&
                    cmd.finger_position_rad == cmd_.finger_position_rad &&
                    cmd.finger_velocity_rad_s == cmd_.finger_velocity_rad_s &&
                    cmd.finger_torque_limit_nm == cmd_.finger_torque_limit_nm &&
                    cmd.spread_mode == cmd_.spread_mode &&
                    cmd.spread_position_rad == cmd_.spread_position_rad;
  if (!same) {
    if (welded_) unweld_requested_ = true;
    still_steps_ = 0;
  }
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
    // hold torque), so a load on the fingertip also loads the proximal drive. It follows the
    // proximal link's own motion, not the commanded one: with the proximal link stopped by a
    // load, a distal link driven at the commanded speed (and the hold torque) would go on
    // squeezing whatever it touches until the stall is detected (30 ms; measured on cylinder4:
    // 17-21 N at a 15 N limit), which one motor behind one coupling cannot do.
    servo(distal_joint_[f], qd, coupling * qp, coupling * proximalVelocityRadS(f), 4.0 * speed,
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
  if (welded_ && unweld_requested_) unweld();
  if (welded_) {
    // The links' weight at their own centres (the palm body carries their mass).
    dVector3 g;
    dWorldGetGravity(dBodyGetWorld(palm_), g);
    const Eigen::Vector3d palm_c = toEigen(dBodyGetPosition(palm_));
    dBodyAddForceAtPos(palm_, params_.palm_mass_kg * g[0], params_.palm_mass_kg * g[1],
                       params_.palm_mass_kg * g[2], palm_c.x(), palm_c.y(), palm_c.z());
    const Eigen::Isometry3d palm = bodyPose(palm_);
    for (const WeldLink& l : weld_links_) {
      const Eigen::Vector3d c = palm * l.palm_T_body.translation();
      dBodyAddForceAtPos(palm_, l.mass_kg * g[0], l.mass_kg * g[1], l.mass_kg * g[2], c.x(),
                         c.y(), c.z());
    }
    return;
  }
  for (int f = 0; f < kNumFingers; ++f) {
    fingerPreStep(f);
    drive_[f].distal_held_at_stop_nm = hingeHeldAtStopTorque(distal_joint_[f]);
  }
  spreadPreStep();
}

void HandModel::postStep() {
  if (welded_) {
    readWeldedLoads();
    return;
  }
  for (int f = 0; f < kNumFingers; ++f) fingerPostStep(f);
  if (weld_enabled_ && weldable()) {
    if (++still_steps_ >= kStillStepsToWeld) weld();
  } else {
    still_steps_ = 0;
  }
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

void HandModel::addLinkForce(int finger, bool distal, const Eigen::Vector3d& f,
                             const Eigen::Vector3d& p) {
  if (welded_) {
    dBodyAddForceAtPos(palm_, f.x(), f.y(), f.z(), p.x(), p.y(), p.z());
    weld_forces_.push_back(WeldForce{2 * finger + (distal ? 1 : 0), f, p});
    return;
  }
  still_steps_ = 0;  // a pushed link may move: not still
  dBodyAddForceAtPos(linkBody(finger, distal), f.x(), f.y(), f.z(), p.x(), p.y(), p.z());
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
  if (welded_) return weld_spread_rad_;
  return 0.5 * (dJointGetHingeAngle(spread_joint_[0]) + dJointGetHingeAngle(spread_joint_[1]));
}
double HandModel::spreadVelocityRadS() const {
  if (welded_) return 0.0;
  return 0.5 *
         (dJointGetHingeAngleRate(spread_joint_[0]) + dJointGetHingeAngleRate(spread_joint_[1]));
}
double HandModel::proximalRad(int f) const {
  return welded_ ? weld_qp_[f] : dJointGetHingeAngle(proximal_joint_[f]);
}
double HandModel::distalRad(int f) const {
  return welded_ ? weld_qd_[f] : dJointGetHingeAngle(distal_joint_[f]);
}
double HandModel::proximalVelocityRadS(int f) const {
  return welded_ ? 0.0 : dJointGetHingeAngleRate(proximal_joint_[f]);
}
double HandModel::distalVelocityRadS(int f) const {
  return welded_ ? 0.0 : dJointGetHingeAngleRate(distal_joint_[f]);
}
Eigen::Isometry3d HandModel::distalLinkPose(int f) const {
  if (welded_) return bodyPose(palm_) * weld_links_[2 + 2 * f + 1].palm_T_body;
  return bodyPose(distal_[f]);
}

// ---- welding --------------------------------------------------------------------------------

HandModel::WeldHold HandModel::weldHold(int f) const {
  const HandGeometry& g = params_.geometry;
  const FingerDrive& d = drive_[f];
  if (std::abs(dJointGetHingeAngleRate(proximal_joint_[f])) > kStillSpeedRadS ||
      std::abs(dJointGetHingeAngleRate(distal_joint_[f])) > kStillSpeedRadS)
    return WeldHold::kNone;
  // A held or stalled motor holds its joints through the worm gear.
  if (d.stalled || cmd_.finger_mode[f] == HandCommand::FingerMode::kHold) return WeldHold::kGear;
  if (cmd_.finger_mode[f] == HandCommand::FingerMode::kVelocity &&
      cmd_.finger_velocity_rad_s[f] == 0.0)
    return WeldHold::kGear;
  // A motor still driving: the joint it drives is held by a stop, or by a load the motor
  // cannot move (its torque limit, as the stall logic counts it).
  const double target = commandedTargetRad(f);
  if (!d.breakaway) {
    const double qp = dJointGetHingeAngle(proximal_joint_[f]);
    if (std::abs(target - qp) < 1e-3) return WeldHold::kGear;  // at its target
    if ((target > qp && qp >= g.proximal_max_rad - 1e-3) ||
        (target < qp && qp <= g.proximal_min_rad + 1e-3))
      return WeldHold::kStop;
    if (target > qp && d.proximal_load_nm >= 0.9 * torqueLimitNm(f)) return WeldHold::kLoad;
    return WeldHold::kNone;
  }
  const double qd = dJointGetHingeAngle(distal_joint_[f]);
  const double distal_target = brokenAwayDistalTargetRad(f, target);
  if (std::abs(distal_target - qd) < 1e-3) return WeldHold::kGear;
  if (distal_target > qd && qd >= g.distal_max_rad - 1e-3) return WeldHold::kStop;
  if (distal_target > qd &&
      d.distal_load_nm * params_.distal_gear_ratio >= 0.9 * torqueLimitNm(f))
    return WeldHold::kLoad;
  return WeldHold::kNone;
}

bool HandModel::weldable() const {
  for (int f = 0; f < kNumFingers; ++f)
    if (weldHold(f) == WeldHold::kNone) return false;
  for (dJointID j : spread_joint_)
    if (std::abs(dJointGetHingeAngleRate(j)) > kStillSpeedRadS) return false;
  return true;
}

HandModel::WeldAxis HandModel::axisInPalm(dJointID hinge) const {
  dVector3 axis, anchor;
  dJointGetHingeAxis(hinge, axis);
  dJointGetHingeAnchor(hinge, anchor);
  const Eigen::Isometry3d palm_T_world = bodyPose(palm_).inverse();
  WeldAxis a;
  a.axis = palm_T_world.linear() * toEigen(axis);
  a.anchor = palm_T_world * toEigen(anchor);
  return a;
}

void HandModel::setJointsEnabled(bool enabled) {
  auto set = [enabled](dJointID j) { enabled ? dJointEnable(j) : dJointDisable(j); };
  for (dJointID j : spread_joint_) set(j);
  for (int f = 0; f < kNumFingers; ++f) {
    set(proximal_joint_[f]);
    set(distal_joint_[f]);
  }
}

void HandModel::setPalmMass(double mass_kg, bool gravity) {
  const HandGeometry& g = params_.geometry;
  dMass m;
  dMassSetBoxTotal(&m, mass_kg, g.palm_size_x_m, g.palm_size_y_m, g.palm_thickness_m);
  dBodySetMass(palm_, &m);
  dBodySetGravityMode(palm_, gravity ? 1 : 0);
}

void HandModel::weld() {
  // Everything the getters report, as it is now.
  weld_spread_rad_ = spreadRad();
  for (int f = 0; f < kNumFingers; ++f) {
    weld_qp_[f] = dJointGetHingeAngle(proximal_joint_[f]);
    weld_qd_[f] = dJointGetHingeAngle(distal_joint_[f]);
    weld_proximal_axis_[f] = axisInPalm(proximal_joint_[f]);
    weld_distal_axis_[f] = axisInPalm(distal_joint_[f]);
  }
  for (int k = 0; k < 2; ++k) weld_spread_axis_[k] = axisInPalm(spread_joint_[k]);
  const Eigen::Isometry3d palm_T_world = bodyPose(palm_).inverse();
  for (WeldLink& l : weld_links_) {
    l.palm_T_body = palm_T_world * bodyPose(l.body);
    if (l.geom) {
      const dReal* p = dGeomGetPosition(l.geom);
      dQuaternion q;
      dGeomGetQuaternion(l.geom, q);
      const Eigen::Vector3d pos(p[0], p[1], p[2]);
      dGeomSetBody(l.geom, palm_);
      dGeomSetOffsetWorldPosition(l.geom, pos.x(), pos.y(), pos.z());
      dGeomSetOffsetWorldQuaternion(l.geom, q);
    }
    dBodyDisable(l.body);
  }
  setJointsEnabled(false);
  // The palm body carries the whole hand's mass (as a box of the palm's size; the links'
  // weight is applied at their own centres in preStep, ODE's gravity is off for it).
  setPalmMass(totalMassKg(), false);
  for (int f = 0; f < kNumFingers; ++f) {
    weld_hold_[f] = weldHold(f);
    drive_[f].distal_held_at_stop_nm = 0.0;
  }
  welded_ = true;
  unweld_requested_ = false;
  weld_contacts_.clear();
  weld_forces_.clear();
}

void HandModel::unweld() {
  const Eigen::Isometry3d world_T_palm = bodyPose(palm_);
  const Eigen::Vector3d w = toEigen(dBodyGetAngularVel(palm_));
  for (WeldLink& l : weld_links_) {
    const Eigen::Isometry3d pose = world_T_palm * l.palm_T_body;
    const Eigen::Vector3d p = pose.translation();
    dBodySetPosition(l.body, p.x(), p.y(), p.z());
    const Eigen::Quaterniond q(pose.linear());
    dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
    dBodySetQuaternion(l.body, dq);
    dVector3 v;
    dBodyGetPointVel(palm_, p.x(), p.y(), p.z(), v);
    dBodySetLinearVel(l.body, v[0], v[1], v[2]);
    dBodySetAngularVel(l.body, w.x(), w.y(), w.z());
    dBodySetForce(l.body, 0, 0, 0);
    dBodySetTorque(l.body, 0, 0, 0);
    if (l.geom) {
      dGeomClearOffset(l.geom);
      dGeomSetBody(l.geom, l.body);  // back at the body's frame
    }
    dBodyEnable(l.body);
  }
  setJointsEnabled(true);
  setPalmMass(params_.palm_mass_kg, true);
  welded_ = false;
  unweld_requested_ = false;
  still_steps_ = 0;
  weld_contacts_.clear();
  weld_forces_.clear();
}

void HandModel::contactAdded(dGeomID hand_geom, bool hand_is_body1, const dJointFeedback* fb,
                             const dContactGeom& cg) {
  if (!welded_ || !fb) return;
  for (int f = 0; f < kNumFingers; ++f)
    for (int d = 0; d < 2; ++d)
      if (geoms_[1 + 2 * f + d] == hand_geom)
        weld_contacts_.push_back(WeldContact{2 * f + d, hand_is_body1, fb, toEigen(cg.pos)});
}

void HandModel::readWeldedLoads() {
  // Each joint carries the moments of the forces on the links beyond it about its axis: the
  // contacts and the links' weight, opposing closing as the jointed model's feedback reads.
  dVector3 gv;
  dWorldGetGravity(dBodyGetWorld(palm_), gv);
  const Eigen::Vector3d g = toEigen(gv);
  std::array<double, kNumFingers> prox{}, dist{};
  double spread = 0.0;
  const Eigen::Isometry3d palm = bodyPose(palm_);
  auto add = [&](int link, const Eigen::Vector3d& force, const Eigen::Vector3d& point) {
    const int f = link / 2;
    const bool distal = link % 2 == 1;
    auto moment = [&](const WeldAxis& a) {
      return (palm.linear() * a.axis).dot((point - palm * a.anchor).cross(force));
    };
    // The hinge's torque on its link balances the moment of the load on it.
    prox[f] -= moment(weld_proximal_axis_[f]);
    if (distal) dist[f] -= moment(weld_distal_axis_[f]);
    if (f < 2) spread += moment(weld_spread_axis_[f]);
  };
  for (const WeldContact& c : weld_contacts_)
    add(c.link, toEigen(c.hand_is_body1 ? c.fb->f1 : c.fb->f2), c.point);
  for (const WeldForce& wf : weld_forces_) add(wf.link, wf.force, wf.point);
  weld_forces_.clear();
  for (int f = 0; f < kNumFingers; ++f) {
    for (int d = 0; d < 2; ++d) {
      const WeldLink& l = weld_links_[2 + 2 * f + d];
      add(2 * f + d, l.mass_kg * g, palm * l.palm_T_body.translation());
    }
    drive_[f].proximal_load_nm = prox[f];
    drive_[f].distal_load_nm = dist[f];
  }
  // Loads the welded hand would not hold: a motor or the worm gear would give way, or a
  // motor held back by its load would move on (with a margin below the 0.9 that welded it).
  for (int f = 0; f < kNumFingers; ++f) {
    if (std::abs(prox[f]) > params_.finger_hold_torque_nm ||
        std::abs(dist[f]) > params_.finger_hold_torque_nm)
      unweld_requested_ = true;
    if (weld_hold_[f] == WeldHold::kLoad) {
      const double load =
          drive_[f].breakaway ? dist[f] * params_.distal_gear_ratio : prox[f];
      if (load < 0.8 * torqueLimitNm(f)) unweld_requested_ = true;
    }
  }
  const double spread_yield = spread_mode_ == HandCommand::SpreadMode::kFree
                                  ? 2.0 * params_.spread_free_friction_nm
                                  : params_.spread_max_torque_nm;
  if (std::abs(spread) > spread_yield) unweld_requested_ = true;
}

}  // namespace sim
}  // namespace robust_grasp_primitive
