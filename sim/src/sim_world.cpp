#include "robust_grasp_primitive/sim/sim_world.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include <ode/ode.h>

#include "hand_model.h"
#include "ode_pose.h"
#include "sensor_models.h"

namespace robust_grasp_primitive {
namespace sim {

namespace {

/// Sim time after `steps` steps. With a whole number of microseconds per step (the default
/// 1 ms) it is the step's microsecond count divided by 10^6, correctly rounded: exactly the
/// double every stream's utime turns back into (lcm_io::utimeToSeconds, and ROS stamps through
/// the bridge), so a controller fed in-process sees the same times, bit for bit, as one fed
/// over LCM and ROS. (steps * 0.001 differs from k / 1000 in the last bit for some k, enough
/// to move a timer's ">=" by a tick.)
double stepsToSeconds(int64_t steps, double step_s) {
  const double step_us = step_s * 1e6;
  const double whole_us = std::round(step_us);
  if (whole_us >= 1.0 && std::abs(step_us - whole_us) < 1e-9 && steps < (int64_t{1} << 40))
    return static_cast<double>(steps * static_cast<int64_t>(whole_us)) / 1e6;
  return static_cast<double>(steps) * step_s;
}


void initOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
}

int stepsPerSample(double rate_hz, double step_s) {
  return std::max(1, static_cast<int>(std::lround(1.0 / (rate_hz * step_s))));
}

/// Rotation vector (axis * angle, world frame) that turns `from` into `to`.
Eigen::Vector3d rotationError(const Eigen::Matrix3d& to, const Eigen::Matrix3d& from) {
  const Eigen::AngleAxisd aa(to * from.transpose());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

enum class GeomKind { kHandPad, kHandOther, kObject, kTable, kStatic };

}  // namespace

struct SimWorld::Impl {
  explicit Impl(const SimParams& p, uint64_t seed)
      : params(p),
        noise(seed),
        ft(p.sensors),
        strain(p.sensors),
        tactile_model(p.sensors, p.hand.geometry) {}
  ~Impl();

  void buildWorld();
  void placeObject(const ObjectSpec& spec, const Pose& world_T_object);
  void updateFlange();
  void applyWristCoupling();
  void collide();
  static void nearCallback(void* data, dGeomID a, dGeomID b);
  void handlePair(dGeomID a, dGeomID b);
  void createContacts();
  GeomKind kind(dGeomID g) const;
  void readContacts();
  Eigen::Isometry3d palmPose() const;
  HandStateSample measureHand();

  SimParams params;
  SensorNoise noise;
  FtSensorModel ft;
  StrainGaugeModel strain;
  TactileModel tactile_model;

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dGeomID table = nullptr;
  dBodyID object_body = nullptr;
  dGeomID object_geom = nullptr;
  ObjectSpec object;
  std::vector<dGeomID> static_boxes;
  std::unique_ptr<HandModel> hand;

  // The arm's flange: where the palm is commanded to be, moved with bounded speed.
  Eigen::Isometry3d world_T_flange = Eigen::Isometry3d::Identity();
  Eigen::Vector3d flange_linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d flange_angular_velocity = Eigen::Vector3d::Zero();
  WristCommand wrist_cmd;

  double time_s = 0.0;
  int64_t steps = 0;
  int wrist_every = 1, hand_every = 5, tactile_every = 20, state_every = 10;

  Wrench true_wrench;  // sensor frame, without bias/noise
  WristFtSample last_wrist;
  HandStateSample last_hand;
  TactileFrame last_tactile;

  struct PadFeedback {
    int finger;
    bool pad_is_body1;
    std::size_t feedback_index;
    Eigen::Vector3d world_point;
    bool with_object;
  };
  std::vector<dJointFeedback> feedback;  // capacity reserved; addresses handed to ODE
  std::vector<PadFeedback> pad_feedback;
  std::vector<PadContact> pad_contacts;
  std::vector<dContactGeom> contact_buffer;
  /// One step's contacts, collected by handlePair and turned into joints by createContacts.
  struct PendingContact {
    dContact contact;
    dGeomID a, b;
    bool hand_a, hand_involved, object_involved;
  };
  std::vector<PendingContact> pending;
  std::array<double, kNumFingers> true_tip_force{};
  int num_contacts = 0;
};

SimWorld::Impl::~Impl() {
  hand.reset();
  if (contacts) dJointGroupDestroy(contacts);
  if (world) dWorldDestroy(world);  // destroys remaining bodies and joints
  if (space) dSpaceDestroy(space);  // destroys the geoms it holds
}

void SimWorld::Impl::buildWorld() {
  initOdeOnce();
  const PhysicsParams& ph = params.physics;
  world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -ph.gravity_m_s2);
  dWorldSetERP(world, ph.global_erp);
  dWorldSetCFM(world, ph.global_cfm);
  dWorldSetQuickStepNumIterations(world, ph.solver_iterations);
  dWorldSetQuickStepW(world, ph.solver_sor);
  dWorldSetContactSurfaceLayer(world, ph.contact_surface_layer_m);
  dWorldSetContactMaxCorrectingVel(world, ph.contact_max_correcting_vel_m_s);
  // No auto-disable: a resting object must respond at once when a finger touches it.
  dWorldSetAutoDisableFlag(world, 0);
  space = dSimpleSpaceCreate(nullptr);
  contacts = dJointGroupCreate(0);
  table = dCreatePlane(space, 0, 0, 1, 0);
  hand = std::make_unique<HandModel>(world, space, params.hand, ph.step_s, ph.weld_still_hand);
  feedback.reserve(256);
  pending.reserve(256);
  contact_buffer.resize(std::max(1, ph.max_contacts_per_pair));

  const double dt = ph.step_s;
  wrist_every = stepsPerSample(params.sensors.wrist_rate_hz, dt);
  hand_every = stepsPerSample(params.sensors.hand_rate_hz, dt);
  tactile_every = stepsPerSample(params.sensors.tactile_rate_hz, dt);
  state_every = stepsPerSample(params.sensors.sim_state_rate_hz, dt);
}

void SimWorld::Impl::placeObject(const ObjectSpec& spec, const Pose& world_T_object) {
  if (object_geom) dGeomDestroy(object_geom);
  if (object_body) dBodyDestroy(object_body);
  object = spec;
  object_body = dBodyCreate(world);
  dMass m;
  if (spec.shape == ObjectSpec::Shape::kBox) {
    dMassSetBoxTotal(&m, spec.mass_kg, spec.size_m.x(), spec.size_m.y(), spec.size_m.z());
    object_geom = dCreateBox(space, spec.size_m.x(), spec.size_m.y(), spec.size_m.z());
  } else {
    const double r = 0.5 * spec.size_m.x();
    dMassSetCylinderTotal(&m, spec.mass_kg, 3, r, spec.size_m.z());
    object_geom = dCreateCylinder(space, r, spec.size_m.z());
  }
  dBodySetMass(object_body, &m);
  dGeomSetBody(object_geom, object_body);
  setBodyPose(object_body, world_T_object.toIsometry());
}

Eigen::Isometry3d SimWorld::Impl::palmPose() const {
  // The palm body's centre of mass sits half a palm thickness behind the palm face.
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0, 0, 0.5 * params.hand.geometry.palm_thickness_m);
  return bodyPose(hand->palmBody()) * offset;
}

void SimWorld::Impl::updateFlange() {
  const ArmParams& arm = params.arm;
  const double dt = params.physics.step_s;
  auto limit = [](double requested, double dflt, double hard) {
    return std::min(requested > 0.0 ? requested : dflt, hard);
  };
  const double v_max =
      limit(wrist_cmd.max_linear_speed_m_s, arm.default_linear_speed_m_s, arm.max_linear_speed_m_s);
  const double w_max = limit(wrist_cmd.max_angular_speed_rad_s, arm.default_angular_speed_rad_s,
                             arm.max_angular_speed_rad_s);
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Vector3d dr = Eigen::Vector3d::Zero();
  switch (wrist_cmd.mode) {
    case WristCommand::Mode::kHold:
      break;
    case WristCommand::Mode::kPose: {
      dp = wrist_cmd.target.position_m - world_T_flange.translation();
      const double n = dp.norm();
      if (n > v_max * dt) dp *= v_max * dt / n;
      dr = rotationError(wrist_cmd.target.orientation.normalized().toRotationMatrix(),
                         world_T_flange.linear());
      const double a = dr.norm();
      if (a > w_max * dt) dr *= w_max * dt / a;
      break;
    }
    case WristCommand::Mode::kTwist: {
      Eigen::Vector3d v = wrist_cmd.linear_velocity_m_s;
      if (v.norm() > v_max) v *= v_max / v.norm();
      Eigen::Vector3d w = wrist_cmd.angular_velocity_rad_s;
      if (w.norm() > w_max) w *= w_max / w.norm();
      dp = v * dt;
      dr = w * dt;
      break;
    }
  }
  world_T_flange.translation() += dp;
  if (dr.norm() > 0.0) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix() * world_T_flange.linear();
    world_T_flange.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  }
  flange_linear_velocity = dp / dt;
  flange_angular_velocity = dr / dt;
}

void SimWorld::Impl::applyWristCoupling() {
  // The flange pulls the hand toward the commanded pose through a spring-damper at the sensor
  // (the arm's servo stiffness in series with the sensor). The wrench it applies to the hand is
  // what the F/T sensor measures.
  const ArmParams& arm = params.arm;
  const Eigen::Vector3d sensor_in_palm(0, 0, -params.hand.geometry.palm_thickness_m);
  const Eigen::Isometry3d world_T_palm = palmPose();
  const Eigen::Vector3d s_palm = world_T_palm * sensor_in_palm;
  const Eigen::Vector3d s_flange = world_T_flange * sensor_in_palm;
  dVector3 vp;
  dBodyGetPointVel(hand->palmBody(), s_palm.x(), s_palm.y(), s_palm.z(), vp);
  const Eigen::Vector3d v_flange =
      flange_linear_velocity +
      flange_angular_velocity.cross(s_flange - world_T_flange.translation());
  const Eigen::Vector3d force = arm.linear_stiffness_n_m * (s_flange - s_palm) +
                                arm.linear_damping_n_s_m * (v_flange - toEigen(vp));
  const Eigen::Vector3d w_palm = toEigen(dBodyGetAngularVel(hand->palmBody()));
  const Eigen::Vector3d torque =
      arm.angular_stiffness_nm_rad * rotationError(world_T_flange.linear(), world_T_palm.linear()) +
      arm.angular_damping_nm_s_rad * (flange_angular_velocity - w_palm);
  dBodyAddForceAtPos(hand->palmBody(), force.x(), force.y(), force.z(), s_palm.x(), s_palm.y(),
                     s_palm.z());
  dBodyAddTorque(hand->palmBody(), torque.x(), torque.y(), torque.z());
  const Eigen::Matrix3d rt = world_T_palm.linear().transpose();
  true_wrench.force_n = rt * force;
  true_wrench.torque_nm = rt * torque;
}

GeomKind SimWorld::Impl::kind(dGeomID g) const {
  if (g == object_geom) return GeomKind::kObject;
  if (g == table) return GeomKind::kTable;
  if (hand->distalFingerOfGeom(g) >= 0) return GeomKind::kHandPad;
  if (hand->isHandGeom(g)) return GeomKind::kHandOther;
  return GeomKind::kStatic;
}

void SimWorld::Impl::nearCallback(void* data, dGeomID a, dGeomID b) {
  static_cast<Impl*>(data)->handlePair(a, b);
}

void SimWorld::Impl::handlePair(dGeomID a, dGeomID b) {
  const GeomKind ka = kind(a);
  const GeomKind kb = kind(b);
  auto is_hand = [](GeomKind k) { return k == GeomKind::kHandPad || k == GeomKind::kHandOther; };
  auto is_fixed = [](GeomKind k) { return k == GeomKind::kTable || k == GeomKind::kStatic; };
  if (is_hand(ka) && is_hand(kb)) return;  // the hand's own links never collide
  if (is_fixed(ka) && is_fixed(kb)) return;

  const PhysicsParams& ph = params.physics;
  const bool soft = ka == GeomKind::kHandPad || kb == GeomKind::kHandPad ||
                    ka == GeomKind::kHandOther || kb == GeomKind::kHandOther;
  // The palm is hard; the finger links carry elastomer.
  // By geometry, not body: a welded hand's links are on the palm body too.
  const bool palm_involved = hand->isPalmGeom(a) || hand->isPalmGeom(b);
  const bool pad_like = soft && !palm_involved;
  const double kp = pad_like ? ph.pad_contact_stiffness_n_m : ph.hard_contact_stiffness_n_m;
  const double kd = pad_like ? ph.pad_contact_damping_n_s_m : ph.hard_contact_damping_n_s_m;
  const double h = ph.step_s;
  const double erp = h * kp / (h * kp + kd);
  const double cfm = 1.0 / (h * kp + kd);
  double mu;
  const bool object_involved = ka == GeomKind::kObject || kb == GeomKind::kObject;
  if (object_involved && (is_hand(ka) || is_hand(kb)))
    mu = std::min(ph.pad_friction, object.friction);
  else if (object_involved)
    mu = std::min(ph.table_friction, object.friction);
  else
    mu = std::min(ph.pad_friction, ph.table_friction);

  std::vector<dContactGeom>& cg = contact_buffer;
  int n = dCollide(a, b, static_cast<int>(cg.size()), cg.data(), sizeof(dContactGeom));
  // A convex fingertip on a face: one contact per pad and object (PhysicsParams::
  // pad_patch_radius_m), at the depth-weighted centre of the pad box's contacts, along their
  // mean normal, as deep as the deepest.
  const double patch_m = ph.pad_patch_radius_m;
  const bool pad_object =
      object_involved && (ka == GeomKind::kHandPad || kb == GeomKind::kHandPad);
  if (patch_m > 0.0 && pad_object && n > 1) {
    dContactGeom m = cg[0];
    Eigen::Vector3d pos = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    double weight = 0.0;
    for (int i = 0; i < n; ++i) {
      const double w = std::max(cg[i].depth, 1e-9);
      pos += w * Eigen::Vector3d(cg[i].pos[0], cg[i].pos[1], cg[i].pos[2]);
      normal += Eigen::Vector3d(cg[i].normal[0], cg[i].normal[1], cg[i].normal[2]);
      weight += w;
      m.depth = std::max(m.depth, cg[i].depth);
    }
    pos /= weight;
    for (int k = 0; k < 3; ++k) m.pos[k] = pos[k];
    if (normal.norm() > 0.0) {
      normal.normalize();
      for (int k = 0; k < 3; ++k) m.normal[k] = normal[k];
    }
    cg[0] = m;
    n = 1;
  }
  for (int i = 0; i < n; ++i) {
    PendingContact p{};
    p.contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    p.contact.surface.mu = mu;
    p.contact.surface.soft_erp = erp;
    p.contact.surface.soft_cfm = cfm;
    if (patch_m > 0.0 && pad_object) {
      // Spinning friction of a Hertzian circular patch: torque up to (3 pi / 16) mu a N
      // (Johnson, Contact Mechanics, 1985, Sec. 7.4); no rolling resistance.
      p.contact.surface.mode |= dContactRolling;
      p.contact.surface.rho = 0.0;
      p.contact.surface.rho2 = 0.0;
      p.contact.surface.rhoN = mu * 3.0 * M_PI / 16.0 * patch_m;
    }
    p.contact.geom = cg[i];
    p.a = a;
    p.b = b;
    p.hand_a = is_hand(ka);
    p.hand_involved = p.hand_a || is_hand(kb);
    p.object_involved = object_involved;
    pending.push_back(p);
  }
}

void SimWorld::Impl::createContacts() {
  // In the reverse of the order collision found them: ODE's direct solver then pivots less
  // (docs/sim_parameters.md, "Speed"); the contacts and their parameters are the same.
  for (auto it = pending.rbegin(); it != pending.rend(); ++it) {
    const PendingContact& p = *it;
    const dGeomID a = p.a, b = p.b;
    const dJointID j = dJointCreateContact(world, contacts, &p.contact);
    const dBodyID b1 = dGeomGetBody(a);
    dJointAttach(j, b1, dGeomGetBody(b));
    ++num_contacts;
    if (!p.hand_involved) continue;
    const bool hand_a = p.hand_a;
    const bool object_involved = p.object_involved;
    const dContactGeom* cg = &p.contact.geom;
    const dGeomID hand_geom = hand_a ? a : b;
    dJointFeedback* fb = nullptr;
    if (feedback.size() < feedback.capacity()) {
      feedback.emplace_back();
      fb = &feedback.back();
      dJointSetFeedback(j, fb);
    }
    // ODE swaps the bodies of a joint attached to none first: its f1 is then the hand's.
    const bool hand_is_body1 = hand_a || b1 == nullptr;
    hand->contactAdded(hand_geom, hand_is_body1, fb, *cg);
    const int pad = hand->distalFingerOfGeom(hand_geom);
    if (pad >= 0 && fb) {
      pad_feedback.push_back(PadFeedback{pad, hand_is_body1, feedback.size() - 1,
                                         toEigen(cg->pos), object_involved});
    }
  }
}

void SimWorld::Impl::collide() {
  dJointGroupEmpty(contacts);
  feedback.clear();
  pad_feedback.clear();
  num_contacts = 0;
  hand->beginContacts();
  pending.clear();
  dSpaceCollide(space, this, &Impl::nearCallback);
  createContacts();
}

void SimWorld::Impl::readContacts() {
  const HandGeometry& g = params.hand.geometry;
  pad_contacts.clear();
  true_tip_force.fill(0.0);
  for (std::size_t i = 0; i < pad_feedback.size(); ++i) {
    const PadFeedback& pf = pad_feedback[i];
    const dJointFeedback& fb = feedback[pf.feedback_index];
    const Eigen::Vector3d f_on_pad = toEigen(pf.pad_is_body1 ? fb.f1 : fb.f2);
    const Eigen::Isometry3d link = hand->distalLinkPose(pf.finger);
    const Eigen::Vector3d n = link.linear().col(2);
    const double normal = -f_on_pad.dot(n);
    if (normal <= 0.0) continue;
    const Eigen::Vector3d local = link.inverse() * pf.world_point;
    if (pf.with_object) true_tip_force[pf.finger] += normal;
    // Only loads on the inner face reach the sensing elements.
    if (local.z() < 0.5 * g.finger_thickness_m - 0.003) continue;
    pad_contacts.push_back(
        PadContact{pf.finger, local.x() + 0.5 * g.distal_length_m, local.y(), normal});
  }
}

HandStateSample SimWorld::Impl::measureHand() {
  const SensorParams& sp = params.sensors;
  const double res = sp.noise ? sp.encoder_resolution_rad : 0.0;
  HandStateSample s;
  s.time_s = time_s;
  s.spread_rad = quantize(hand->spreadRad(), res);
  s.spread_velocity_rad_s = hand->spreadVelocityRadS();
  s.spread_driven = hand->spreadDriven();
  for (int f = 0; f < kNumFingers; ++f) {
    FingerState& fs = s.fingers[f];
    fs.proximal_rad = quantize(hand->proximalRad(f), res);
    fs.distal_rad = quantize(hand->distalRad(f), res);
    fs.proximal_velocity_rad_s = hand->proximalVelocityRadS(f);
    fs.distal_velocity_rad_s = hand->distalVelocityRadS(f);
    fs.strain_raw = strain.measure(f, hand->distalJointTorqueNm(f), noise, &fs.strain_torque_nm);
    fs.breakaway = hand->breakaway(f);
    fs.stalled = hand->stalled(f);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------

SimWorld::SimWorld(const SimParams& params, uint64_t seed) {
  const std::string err = params.validate();
  if (!err.empty()) throw ConfigError("sim parameters: " + err);
  impl_ = std::make_unique<Impl>(params, seed);
  impl_->buildWorld();
}

SimWorld::~SimWorld() = default;

void SimWorld::reset(const ObjectSpec& object, const Pose& world_T_object, const Pose& world_T_palm,
                     uint64_t seed) {
  Impl& m = *impl_;
  const std::string err = validateObjectSpec(object);
  if (!err.empty()) throw ConfigError("object: " + err);
  // ODE's quick-step solver shuffles constraints with its global generator: seed it so the
  // same seed gives the same trajectory.
  dRandSetSeed(static_cast<unsigned long>(seed));
  m.noise.reseed(seed);
  m.ft.resetBias(m.noise);
  m.strain.resetBias(m.noise);
  dJointGroupEmpty(m.contacts);
  m.feedback.clear();
  m.pad_feedback.clear();
  m.placeObject(object, world_T_object);
  const Eigen::Isometry3d palm = world_T_palm.toIsometry();
  m.hand->place(palm);
  m.world_T_flange = palm;
  m.flange_linear_velocity.setZero();
  m.flange_angular_velocity.setZero();
  m.wrist_cmd = WristCommand{};
  m.wrist_cmd.mode = WristCommand::Mode::kHold;
  m.time_s = 0.0;
  m.steps = 0;
  m.true_wrench = Wrench{};
  m.last_wrist = WristFtSample{};
  m.last_hand = m.measureHand();
  m.last_tactile = m.tactile_model.render(0.0, {}, m.noise);
}

Pose SimWorld::restingPose(const ObjectSpec& object, double x, double y, double yaw_rad) {
  Pose p;
  p.position_m = Eigen::Vector3d(x, y, 0.5 * object.height());
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  return p;
}

Pose SimWorld::palmDownPose(const Eigen::Vector3d& position, double yaw_rad) {
  Pose p;
  p.position_m = position;
  // Hand Z points down, hand X along world X: a half turn about world X, then the yaw.
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  return p;
}

void SimWorld::resetDefault(const ObjectSpec& object, uint64_t seed) {
  const Pose obj = restingPose(object, 0.0, 0.0, 0.0);
  const Pose palm = palmDownPose(Eigen::Vector3d(0, 0, object.height() + 0.25), 0.0);
  reset(object, obj, palm, seed);
}

bool SimWorld::setHandCommand(const HandCommand& cmd) {
  for (int f = 0; f < kNumFingers; ++f) {
    if (!std::isfinite(cmd.finger_position_rad[f]) ||
        !std::isfinite(cmd.finger_velocity_rad_s[f]) ||
        !std::isfinite(cmd.finger_torque_limit_nm[f]) || cmd.finger_torque_limit_nm[f] < 0.0)
      return false;
    const auto mode = static_cast<int>(cmd.finger_mode[f]);
    if (mode < 0 || mode > 2) return false;
  }
  const auto smode = static_cast<int>(cmd.spread_mode);
  if (!std::isfinite(cmd.spread_position_rad) || smode < 0 || smode > 2) return false;
  impl_->hand->setCommand(cmd);
  return true;
}

bool SimWorld::setWristCommand(const WristCommand& cmd) {
  const auto mode = static_cast<int>(cmd.mode);
  if (mode < 0 || mode > 2) return false;
  if (!cmd.linear_velocity_m_s.allFinite() || !cmd.angular_velocity_rad_s.allFinite() ||
      !std::isfinite(cmd.max_linear_speed_m_s) || !std::isfinite(cmd.max_angular_speed_rad_s) ||
      cmd.max_linear_speed_m_s < 0.0 || cmd.max_angular_speed_rad_s < 0.0)
    return false;
  if (cmd.mode == WristCommand::Mode::kPose && !cmd.target.isValid(1e-3)) return false;
  impl_->wrist_cmd = cmd;
  return true;
}

void SimWorld::stepPhysicsOnly() {
  Impl& m = *impl_;
  m.hand->preStep();
  m.updateFlange();
  m.applyWristCoupling();
  m.collide();
  if (m.params.physics.use_quickstep)
    dWorldQuickStep(m.world, m.params.physics.step_s);
  else
    dWorldStep(m.world, m.params.physics.step_s);
  m.hand->postStep();
  ++m.steps;
  m.time_s = stepsToSeconds(m.steps, m.params.physics.step_s);
}

StepOutput SimWorld::step() {
  Impl& m = *impl_;
  stepPhysicsOnly();
  m.readContacts();

  StepOutput out;
  if (m.steps % m.wrist_every == 0) {
    m.last_wrist.time_s = m.time_s;
    m.last_wrist.wrench = m.ft.measure(m.true_wrench, m.noise);
    out.wrist = m.last_wrist;
  }
  if (m.steps % m.hand_every == 0) {
    m.last_hand = m.measureHand();
    out.hand = m.last_hand;
  }
  if (m.steps % m.tactile_every == 0) {
    m.last_tactile = m.tactile_model.render(m.time_s, m.pad_contacts, m.noise);
    out.tactile = m.last_tactile;
  }
  out.sim_state_due = m.steps % m.state_every == 0;
  return out;
}

double SimWorld::timeS() const {
  return impl_->time_s;
}
int64_t SimWorld::stepCount() const {
  return impl_->steps;
}
const SimParams& SimWorld::params() const {
  return impl_->params;
}
HandStateSample SimWorld::handState() const {
  return impl_->last_hand;
}
WristFtSample SimWorld::wristFt() const {
  return impl_->last_wrist;
}
TactileFrame SimWorld::tactile() const {
  return impl_->last_tactile;
}
Wrench SimWorld::wristBias() const {
  return impl_->ft.bias();
}

GroundTruth SimWorld::groundTruth() const {
  const Impl& m = *impl_;
  GroundTruth g;
  g.time_s = m.time_s;
  g.step_count = m.steps;
  g.world_T_palm = Pose::fromIsometry(m.palmPose());
  g.world_T_flange = Pose::fromIsometry(m.world_T_flange);
  g.world_T_object = Pose::fromIsometry(bodyPose(m.object_body));
  g.object_name = m.object.name;
  g.object_linear_velocity_m_s = toEigen(dBodyGetLinearVel(m.object_body));
  g.true_wrist_wrench = m.true_wrench;
  g.true_fingertip_force_n = m.true_tip_force;
  g.num_contacts = m.num_contacts;
  return g;
}

void SimWorld::applyPalmForce(const Eigen::Vector3d& f, const Eigen::Vector3d& p) {
  dBodyAddForceAtPos(impl_->hand->palmBody(), f.x(), f.y(), f.z(), p.x(), p.y(), p.z());
}

void SimWorld::applyFingerForce(int finger, bool distal, const Eigen::Vector3d& f,
                                const Eigen::Vector3d& p) {
  if (finger < 0 || finger >= kNumFingers) return;
  impl_->hand->addLinkForce(finger, distal, f, p);
}

bool SimWorld::handWelded() const {
  return impl_->hand->welded();
}

Pose SimWorld::distalLinkPose(int finger) const {
  return Pose::fromIsometry(impl_->hand->distalLinkPose(finger));
}

void SimWorld::applyObjectForce(const Eigen::Vector3d& f, const Eigen::Vector3d& p) {
  dBodyAddForceAtPos(impl_->object_body, f.x(), f.y(), f.z(), p.x(), p.y(), p.z());
}

int SimWorld::addStaticBox(const Pose& world_T_box, const Eigen::Vector3d& size_m) {
  dGeomID g = dCreateBox(impl_->space, size_m.x(), size_m.y(), size_m.z());
  const Eigen::Vector3d p = world_T_box.position_m;
  dGeomSetPosition(g, p.x(), p.y(), p.z());
  const Eigen::Quaterniond q = world_T_box.orientation.normalized();
  dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dGeomSetQuaternion(g, dq);
  impl_->static_boxes.push_back(g);
  return static_cast<int>(impl_->static_boxes.size()) - 1;
}

void SimWorld::clearStaticBoxes() {
  for (dGeomID g : impl_->static_boxes) dGeomDestroy(g);
  impl_->static_boxes.clear();
}

}  // namespace sim
}  // namespace robust_grasp_primitive
