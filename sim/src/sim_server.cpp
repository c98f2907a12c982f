// grasp_sim's LCM front end. See sim_server.h for the threading model.
//
// Wall time (steady_clock) is read only here, for pacing, lockstep timeouts and statistics; the
// world itself is stepped with its fixed step and never sees a clock, so a run's physics does
// not depend on how fast this loop goes.
#include "robust_grasp_primitive/sim/sim_server.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "robust_grasp_primitive/lcm/channels.h"
#include "robust_grasp_primitive/lcm/codec.h"
#include "robust_grasp_primitive/lcm/conversions.h"
#include "robust_grasp_primitive/lcm/subscribe.h"
#include "robust_grasp_primitive/lcm/udpm_receive_socket.h"
#include "robust_grasp_primitive/sim/fault_publishing.h"

namespace robust_grasp_primitive {
namespace sim {

namespace {

using Clock = std::chrono::steady_clock;

/// SimWorld::resetDefault puts the open hand this far above the object's top; a RESET without
/// a palm pose uses the same clearance so that both give the same scene.
constexpr double kDefaultPalmClearanceM = 0.25;
/// While paused, SIM_STATE still goes out at this wall rate so observers see PAUSED.
constexpr double kPausedSimStatePeriodS = 0.1;
/// If pacing falls behind wall time by more than this, resynchronise instead of bursting to
/// catch up (a burst would flood subscribers and make the sim jump).
constexpr double kMaxPacingLagS = 0.1;
/// Longest single blocking wait, so that stop() is honoured promptly inside every wait.
constexpr int kMaxWaitChunkMs = 10;
/// Upper bound on messages handled per drain, so a peer that republishes from inside a handler
/// (or a flood on udpm) cannot keep one step from ever finishing.
constexpr int kMaxMessagesPerDrain = 10000;
/// A quaternion further than this from unit norm is refused rather than silently normalised.
constexpr double kQuaternionNormTolerance = 1e-3;
/// STEP larger than this is refused: an hour of 1 kHz physics is surely a typo.
constexpr int64_t kMaxPendingSteps = 3600 * 1000;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// First five, then every hundredth: enough to see a problem without flooding stderr.
bool shouldReport(int64_t count) {
  return count <= 5 || count % 100 == 0;
}

int32_t clampToInt32(int64_t v) {
  return static_cast<int32_t>(std::min<int64_t>(v, std::numeric_limits<int32_t>::max()));
}

bool allFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

/// Empty when (position, wxyz) is a usable pose, else why not. `what` names the field.
std::string checkPoseArrays(const double position[3], const double wxyz[4],
                            const std::string& what) {
  if (!allFinite(position, 3)) return what + " position is not finite";
  if (!allFinite(wxyz, 4)) return what + " orientation is not finite";
  const double norm =
      std::sqrt(wxyz[0] * wxyz[0] + wxyz[1] * wxyz[1] + wxyz[2] * wxyz[2] + wxyz[3] * wxyz[3]);
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    std::ostringstream s;
    s << what << " orientation is not a unit quaternion (norm " << norm << ")";
    return s.str();
  }
  return {};
}

Pose normalisedPose(const double position[3], const double wxyz[4]) {
  Pose p = lcm_io::poseFromArrays(position, wxyz);
  p.orientation.normalize();
  return p;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

template <class T>
void publishEncoded(lcm::LCM& lcm, const char* channel, const T& msg) {
  const std::vector<uint8_t> bytes = lcm_io::encode(msg);
  lcm.publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
}

std::string lcmOpenError(const std::string& url) {
  std::string msg = "could not open LCM at '" + url + "'";
  if (url.rfind("udpm://", 0) == 0 || url.empty()) {
    msg +=
        ": UDP multicast needs a route; on a machine without one, add it with "
        "`ip route add 224.0.0.0/4 dev lo` (as root), or use --lcm-url memq:// for a "
        "single-process run";
  } else {
    msg += ": check the URL (e.g. udpm://239.255.76.67:7667?ttl=0 or memq://)";
  }
  return msg;
}

lcm::LCM* requireLcm(lcm::LCM* lcm) {
  // Checked before Impl is built: a null here must not fall back to opening options.lcm_url.
  if (!lcm) throw std::invalid_argument("SimServer: shared LCM instance is null");
  return lcm;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void publishSimState(lcm::LCM& lcm, const SimWorld& world, const SimStateStatus& status,
                     SimServerStats* stats) {
  const GroundTruth gt = world.groundTruth();
  rgp_lcm::sim_state_t m{};
  m.utime = lcm_io::secondsToUtime(gt.time_s);
  m.step_count = gt.step_count;
  lcm_io::poseToArrays(gt.world_T_palm, m.palm_position_m, m.palm_orientation_wxyz);
  lcm_io::poseToArrays(gt.world_T_flange, m.flange_position_m, m.flange_orientation_wxyz);
  m.object_name = gt.object_name;
  lcm_io::poseToArrays(gt.world_T_object, m.object_position_m, m.object_orientation_wxyz);
  // Not a ?: of the two constants: that would bind lcm-gen's in-class constants, which have no
  // out-of-line definition, and fail to link without optimisation.
  if (status.paused) {
    m.status = rgp_lcm::sim_state_t::PAUSED;
  } else {
    m.status = rgp_lcm::sim_state_t::RUNNING;
  }
  m.lockstep = status.lockstep;
  m.malformed_commands = clampToInt32(status.malformed_commands);
  m.rejected_commands = clampToInt32(status.rejected_commands);
  m.lockstep_timeouts = clampToInt32(status.lockstep_timeouts);
  publishEncoded(lcm, lcm_io::kChannelSimState, m);
  ++stats->published_sim_state;
}

int64_t publishStepOutput(lcm::LCM& lcm, const SimWorld& world, const StepOutput& out,
                          const SimStateStatus& status, SimServerStats* stats) {
  int64_t hand_utime = -1;
  if (out.wrist) {
    publishEncoded(lcm, lcm_io::kChannelWristFt, lcm_io::toLcm(*out.wrist));
    ++stats->published_wrist_ft;
  }
  if (out.hand) {
    const rgp_lcm::hand_state_t m = lcm_io::toLcm(*out.hand);
    publishEncoded(lcm, lcm_io::kChannelHandState, m);
    ++stats->published_hand_state;
    hand_utime = m.utime;
  }
  if (out.tactile) {
    publishEncoded(lcm, lcm_io::kChannelTactile, lcm_io::toLcm(*out.tactile));
    ++stats->published_tactile;
  }
  if (out.sim_state_due) publishSimState(lcm, world, status, stats);
  return hand_utime;
}

// ---------------------------------------------------------------------------------------------
struct SimServer::Impl {
  SimOptions options;
  ObjectCatalog catalog;
  const ObjectSpec* object = nullptr;  // points into catalog; catalog is never changed later
  std::unique_ptr<SimWorld> world;
  std::unique_ptr<lcm::LCM> owned_lcm;
  lcm::LCM* lcm = nullptr;
  std::vector<lcm::Subscription*> subscriptions;
  /// An owned udpm:// instance only publishes; commands come in here (lcm/udpm_receive_socket.h).
  std::unique_ptr<lcm_io::UdpmReceiveSocket> command_socket;
  std::atomic<bool> stop_requested{false};
  ProgressCallback progress;

  SimServerStats stats;
  bool paused = false;
  int64_t pending_steps = 0;  // STEP requests not yet run
  /// Lockstep, per command channel (HAND_COMMAND, WRIST_COMMAND): the largest utime decoded
  /// since the last reset and the lockstep_answer mask of the command that carried it.
  struct AnswerTrack {
    int64_t utime = std::numeric_limits<int64_t>::min();
    int mask = 0;
  };
  AnswerTrack hand_answer, wrist_answer;
  /// Incremented by every RESET, so that waits and pacing notice that time jumped.
  uint64_t reset_epoch = 0;
  int hand_states_since_lockstep = 0;
  int steps_since_lockstep = 0;
  /// --faults: the WRIST_FTs published since the last reset (newest utime, repeats of it), the
  /// repeats when the last lockstep wait ended, and the largest utime of the commands handled
  /// since then (lockstepWait's `fresh`).
  WristOnWire wrist_on_wire;
  int64_t wrist_repeats_at_last_wait = 0;
  int64_t fresh_answer_utime = std::numeric_limits<int64_t>::min();
  /// --faults: applied to what each step publishes (null = none). See fault_publishing.h.
  std::unique_ptr<FaultInjector> faults;

  Impl(const SimOptions& opts, const SimParams& params, lcm::LCM* shared) : options(opts) {
    catalog = ObjectCatalog::builtin();
    if (!options.objects_file.empty()) catalog.loadYamlFile(options.objects_file);
    object = &catalog.get(options.object);
    if (options.rate_mode == SimOptions::RateMode::kFactor &&
        !(std::isfinite(options.rate_factor) && options.rate_factor > 0.0)) {
      throw ConfigError("--rate factor must be a positive number");
    }
    if (!(options.lockstep_timeout_s >= 0.0) || !(options.lockstep_period_s > 0.0)) {
      throw ConfigError("lockstep period must be > 0 and its timeout >= 0");
    }

    const SimParams p = withOptions(params, options);
    world = std::make_unique<SimWorld>(p, options.seed);
    world->resetDefault(*object, options.seed);
    if (!options.faults.empty()) {
      faults = std::make_unique<FaultInjector>(options.faults, p.sensors, options.seed);
    }

    if (shared) {
      lcm = shared;
    } else {
      owned_lcm = std::make_unique<lcm::LCM>(options.lcm_url);
      if (!owned_lcm->good()) throw std::runtime_error(lcmOpenError(options.lcm_url));
      if (lcm_io::UdpmReceiveSocket::handles(options.lcm_url)) {
        // LCM's udpm receive side is never set up (nothing subscribes through owned_lcm): the
        // commands are read from a socket of our own, joined to the same group and port. Its
        // self test, like LCM's, makes a machine without a multicast route fail here, once.
        try {
          command_socket = lcm_io::UdpmReceiveSocket::openSelfTested(options.lcm_url, *owned_lcm);
        } catch (const std::exception& e) {
          throw std::runtime_error(lcmOpenError(options.lcm_url) + " (" + e.what() + ")");
        }
      } else if (owned_lcm->getFileno() < 0) {
        // Other providers set up their receive side lazily too; fail here, once, instead of
        // retrying at every handle.
        throw std::runtime_error(lcmOpenError(options.lcm_url) +
                                 " (LCM could not receive: its self test failed)");
      }
      lcm = owned_lcm.get();
    }
    if (!lcm->good()) throw std::runtime_error(lcmOpenError("(shared instance)"));

    subscribe<&Impl::onHandCommand>(lcm_io::kChannelHandCommand);
    subscribe<&Impl::onWristCommand>(lcm_io::kChannelWristCommand);
    subscribe<&Impl::onSimCommand>(lcm_io::kChannelSimCommand);
  }

  ~Impl() {
    // A shared instance outlives us: our handlers must not be called on a dead Impl.
    for (lcm::Subscription* s : subscriptions) lcm->unsubscribe(s);
  }

  // Not lcm->subscribe(channel, &Impl::method, this): see lcm/subscribe.h (g++ -fsanitize=vptr).
  template <lcm_io::RawHandler<Impl> Handler>
  void subscribe(const char* channel) {
    if (command_socket) {
      command_socket->subscribe(channel, [this](const lcm::ReceiveBuffer* rbuf,
                                                const std::string& ch) { (this->*Handler)(rbuf, ch); });
      return;
    }
    lcm::Subscription* s = lcm_io::subscribeMethod<Impl, Handler>(*lcm, channel, this);
    if (!s) throw std::runtime_error(std::string("could not subscribe to LCM channel ") + channel);
    subscriptions.push_back(s);
  }

  bool stopping() const { return stop_requested.load(std::memory_order_relaxed); }

  SimStateStatus status() const {
    SimStateStatus s;
    s.paused = paused;
    s.lockstep = options.lockstep;
    s.malformed_commands = stats.malformed_commands;
    s.rejected_commands = stats.rejected_commands;
    s.lockstep_timeouts = stats.lockstep_timeouts;
    return s;
  }

  // ---- command handling (runs inside lcm->handle*, in run()'s thread) ----

  template <class T>
  bool decodeOrDrop(const lcm::ReceiveBuffer* rbuf, const std::string& channel, T* msg) {
    const std::string why = lcm_io::decode(rbuf->data, rbuf->data_size, msg);
    if (why.empty()) return true;
    ++stats.malformed_commands;
    if (shouldReport(stats.malformed_commands)) {
      std::fprintf(stderr, "grasp_sim: dropped malformed %s packet (%u bytes): %s (%lld so far)\n",
                   channel.c_str(), rbuf->data_size, why.c_str(),
                   static_cast<long long>(stats.malformed_commands));
    }
    return false;
  }

  void reject(const std::string& channel, const std::string& why) {
    ++stats.rejected_commands;
    if (shouldReport(stats.rejected_commands)) {
      std::fprintf(stderr, "grasp_sim: rejected %s: %s (%lld so far)\n", channel.c_str(),
                   why.c_str(), static_cast<long long>(stats.rejected_commands));
    }
  }

  void noteCommandUtime(AnswerTrack* track, int64_t utime, int8_t mask) {
    // A refused command still answers the state it was computed from: lockstep is about the
    // controller having seen the state, not about whether its values were usable.
    fresh_answer_utime = std::max(fresh_answer_utime, utime);
    if (utime >= track->utime) {
      track->utime = utime;
      track->mask = mask & (rgp_lcm::hand_command_t::ANSWER_HAND |
                            rgp_lcm::hand_command_t::ANSWER_WRIST);
    }
  }

  /// Lockstep: whether the command(s) answering the state stamped `utime` are all here. A
  /// command with lockstep_answer 0 answers alone; one with ANSWER_HAND | ANSWER_WRIST needs
  /// its partner on the other channel too (each channel arrives in order, the two do not).
  bool answered(int64_t utime) const {
    const bool hand = hand_answer.utime >= utime, wrist = wrist_answer.utime >= utime;
    const auto complete = [&](int mask) {
      return (!(mask & rgp_lcm::hand_command_t::ANSWER_HAND) || hand) &&
             (!(mask & rgp_lcm::hand_command_t::ANSWER_WRIST) || wrist);
    };
    return (hand && complete(hand_answer.mask)) || (wrist && complete(wrist_answer.mask));
  }

  /// A command stamped later than the sim's present was computed before a RESET (time went
  /// back): it belongs to the old scene and must not act on the new one.
  bool fromBeforeReset(int64_t utime) const {
    return utime > lcm_io::secondsToUtime(world->timeS());
  }

  void onHandCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    rgp_lcm::hand_command_t m;
    if (!decodeOrDrop(rbuf, channel, &m)) return;
    if (fromBeforeReset(m.utime)) return;
    noteCommandUtime(&hand_answer, m.utime, m.lockstep_answer);
    try {
      if (!world->setHandCommand(lcm_io::fromLcm(m))) reject(channel, "non-finite value");
    } catch (const std::exception& e) {
      reject(channel, e.what());
    }
  }

  void onWristCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    rgp_lcm::wrist_command_t m;
    if (!decodeOrDrop(rbuf, channel, &m)) return;
    if (fromBeforeReset(m.utime)) return;
    noteCommandUtime(&wrist_answer, m.utime, m.lockstep_answer);
    try {
      if (m.mode == rgp_lcm::wrist_command_t::POSE) {
        const std::string why = checkPoseArrays(m.position_m, m.orientation_wxyz, "target");
        if (!why.empty()) return reject(channel, why);
      }
      WristCommand cmd = lcm_io::fromLcm(m);
      if (cmd.mode == WristCommand::Mode::kPose) cmd.target.orientation.normalize();
      if (!world->setWristCommand(cmd)) reject(channel, "non-finite or invalid value");
    } catch (const std::exception& e) {
      reject(channel, e.what());
    }
  }

  void onSimCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    rgp_lcm::sim_command_t m;
    if (!decodeOrDrop(rbuf, channel, &m)) return;
    try {
      switch (m.command) {
        case rgp_lcm::sim_command_t::RESET:
          return handleReset(m, channel);
        case rgp_lcm::sim_command_t::PAUSE:
          paused = true;
          pending_steps = 0;
          return;
        case rgp_lcm::sim_command_t::RESUME:
          paused = false;
          pending_steps = 0;
          return;
        case rgp_lcm::sim_command_t::STEP:
          if (!paused) return reject(channel, "STEP while running (send PAUSE first)");
          if (m.steps <= 0 || pending_steps + m.steps > kMaxPendingSteps) {
            return reject(channel, "STEP steps " + std::to_string(m.steps) + " out of 1.." +
                                       std::to_string(kMaxPendingSteps));
          }
          pending_steps += m.steps;
          return;
        default:
          return reject(channel, "unknown command " + std::to_string(m.command));
      }
    } catch (const std::exception& e) {
      reject(channel, e.what());
    }
  }

  void handleReset(const rgp_lcm::sim_command_t& m, const std::string& channel) {
    const ObjectSpec* spec = object;
    if (!m.object_name.empty()) {
      spec = catalog.find(m.object_name);
      if (!spec) {
        return reject(channel, "RESET: unknown object '" + m.object_name +
                                   "'; known: " + joinNames(catalog.names()));
      }
    }
    std::string why = checkPoseArrays(m.object_position_m, m.object_orientation_wxyz, "object");
    if (why.empty() && m.reset_palm) {
      why = checkPoseArrays(m.palm_position_m, m.palm_orientation_wxyz, "palm");
    }
    if (!why.empty()) return reject(channel, "RESET: " + why);

    const Pose world_T_object = normalisedPose(m.object_position_m, m.object_orientation_wxyz);
    Pose world_T_palm;
    if (m.reset_palm) {
      world_T_palm = normalisedPose(m.palm_position_m, m.palm_orientation_wxyz);
    } else {
      // Height of the object's world-aligned bounding box, so a tilted object is cleared too.
      const Eigen::Vector3d half_world_extent =
          world_T_object.orientation.toRotationMatrix().cwiseAbs() * (0.5 * spec->extent());
      const Eigen::Vector3d above =
          world_T_object.position_m +
          Eigen::Vector3d(0, 0, half_world_extent.z() + kDefaultPalmClearanceM);
      world_T_palm = SimWorld::palmDownPose(above, 0.0);
    }
    const uint64_t seed =
        m.seed_unsigned || m.seed >= 0 ? static_cast<uint64_t>(m.seed) : options.seed;
    world->reset(*spec, world_T_object, world_T_palm, seed);
    if (faults) faults->reset(seed);
    object = spec;
    hand_answer = wrist_answer = AnswerTrack{};
    hand_states_since_lockstep = 0;
    steps_since_lockstep = 0;
    wrist_on_wire = WristOnWire{};
    wrist_repeats_at_last_wait = 0;
    fresh_answer_utime = std::numeric_limits<int64_t>::min();
    ++reset_epoch;
    // Sim time went back: say so at once, before any sensor sample of the new scene (same LCM
    // stream, in order), so that lcm_bridge sends /clock back before it forwards one of them
    // (its SimClock goes back only with SIM_STATE; a sensor stamp may be late).
    publishSimState(*lcm, *world, status(), &stats);
  }

  // ---- LCM pumping ----

  /// Handles everything already pending, without blocking.
  void drain() {
    if (command_socket) {
      command_socket->handle(0, kMaxMessagesPerDrain);
      noteUnreadable();
      return;
    }
    for (int i = 0; i < kMaxMessagesPerDrain; ++i) {
      if (lcm->handleTimeout(0) <= 0) break;
    }
  }

  /// Datagrams the command socket could not read count as malformed commands, as a packet
  /// LCM would have dropped and a command that did not decode do.
  void noteUnreadable() {
    const int64_t unreadable = command_socket->malformed();
    if (unreadable == unreadable_seen) return;
    stats.malformed_commands += unreadable - unreadable_seen;
    unreadable_seen = unreadable;
    if (shouldReport(stats.malformed_commands)) {
      std::fprintf(stderr,
                   "grasp_sim: dropped an unreadable LCM datagram (not one LCM message) (%lld "
                   "malformed so far)\n",
                   static_cast<long long>(stats.malformed_commands));
    }
  }
  int64_t unreadable_seen = 0;

  /// Blocks up to `timeout_ms` for one message, then drains the rest.
  void waitAndDrain(int timeout_ms) {
    if (command_socket) {
      const int r = command_socket->handle(std::max(0, timeout_ms), kMaxMessagesPerDrain);
      noteUnreadable();
      if (r < 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return;
    }
    const int r = lcm->handleTimeout(std::max(0, timeout_ms));
    if (r < 0) {
      // select() was interrupted (a signal) or the provider failed: do not spin on it.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return;
    }
    if (r > 0) drain();
  }

  // ---- the loop ----

  /// Lockstep: waits until the command(s) answering the state stamped `hand_utime` are here.
  /// Commands are only handled here (and while paused), never between two waits, so each one
  /// acts from a step fixed by the state it answers, not by when it happened to arrive.
  /// With `fresh`, any command stamped `hand_utime` or later handled in this wait will do,
  /// even if an earlier one carried that stamp (a frozen wrist's repeats, see stepOnce).
  void lockstepWait(int64_t hand_utime, bool fresh = false) {
    struct EndWait {  // on every exit: what the next wait counts as new
      Impl* self;
      ~EndWait() {
        self->wrist_repeats_at_last_wait = self->wrist_on_wire.repeats;
        self->fresh_answer_utime = std::numeric_limits<int64_t>::min();
      }
    } end_wait{this};
    if (hand_utime < 0) return;  // nothing on the wire the controller could answer yet
    const auto started = Clock::now();
    ++stats.lockstep_waits;
    struct AddWait {
      Impl* self;
      Clock::time_point t0;
      ~AddWait() { self->stats.lockstep_wait_s += secondsSince(t0); }
    } add_wait{this, started};
    const uint64_t epoch = reset_epoch;
    // Steps run by STEP while paused wait too; only a PAUSE that arrives now ends the wait.
    const bool paused_before = paused;
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options.lockstep_timeout_s));
    drain();
    while (!(fresh ? fresh_answer_utime >= hand_utime : answered(hand_utime))) {
      if (stopping() || reset_epoch != epoch || (paused && !paused_before)) return;
      const auto now = Clock::now();
      if (now >= deadline) {
        ++stats.lockstep_timeouts;
        if (shouldReport(stats.lockstep_timeouts)) {
          std::fprintf(stderr,
                       "grasp_sim: lockstep: no command answered the state at utime %lld within "
                       "%.3f s; going on (%lld timeouts so far)\n",
                       static_cast<long long>(hand_utime), options.lockstep_timeout_s,
                       static_cast<long long>(stats.lockstep_timeouts));
        }
        return;
      }
      const auto left_ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count() + 1;
      waitAndDrain(static_cast<int>(std::min<int64_t>(left_ms, kMaxWaitChunkMs)));
    }
  }

  /// One physics step with its publishing and, in lockstep, the wait for the controller.
  void stepOnce() {
    const StepOutput out = world->step();
    ++stats.steps;
    // Under --faults a dropped or held-back HAND_STATE gives -1: no lockstep wait for it
    // (with a lockstep period under HAND_STATE's, the per-step wait falls back on its timeout).
    const int64_t hand_utime =
        faults ? publishFaultedStepOutput(*lcm, *world, out, status(), &stats, faults.get(),
                                          &wrist_on_wire)
               : publishStepOutput(*lcm, *world, out, status(), &stats);
    if (!options.lockstep) return;
    // grasp_primitive_node ticks on WRIST_FT and stamps its answers with the wrench's utime: it
    // cannot answer a state newer than the newest WRIST_FT on the wire. Under --faults that
    // may be older than the step (the step's own dropped, held back or delayed, or the stream
    // frozen at an old stamp), and waiting for more would cost a time-out every period. Then
    // the wait is for an answer to that newest WRIST_FT. If it went out again since the last
    // wait (a frozen stream repeats its old utime; the node ticks on each repeat and answers
    // it, while it drops an older, late one), for an answer handled in this wait.
    const auto wait = [&](int64_t utime) {
      if (!faults || wrist_on_wire.newest_utime >= utime) return lockstepWait(utime);
      lockstepWait(wrist_on_wire.newest_utime, wrist_on_wire.repeats > wrist_repeats_at_last_wait);
    };
    const double hand_period_s = 1.0 / world->params().sensors.hand_rate_hz;
    if (options.lockstep_period_s < hand_period_s - 1e-9) {
      // A control period shorter than HAND_STATE's: wait on every k-th step's state (at one
      // step, after every WRIST_FT, as the in-process bench ticks its controller).
      const int every = std::max(
          1, static_cast<int>(std::lround(options.lockstep_period_s /
                                          world->params().physics.step_s)));
      if (++steps_since_lockstep >= every) {
        steps_since_lockstep = 0;
        wait(lcm_io::secondsToUtime(world->timeS()));
      }
    } else if (hand_utime >= 0) {
      const int every =
          std::max(1, static_cast<int>(std::lround(options.lockstep_period_s / hand_period_s)));
      if (++hand_states_since_lockstep >= every) {
        hand_states_since_lockstep = 0;
        wait(hand_utime);
      }
    }
  }

  /// In lockstep, LCM is handled only in the waits (and while paused): see lockstepWait.
  bool handlesBetweenSteps() const { return !options.lockstep || paused; }

  SimServerStats run() {
    const auto run_start = Clock::now();
    const double step_s = world->params().physics.step_s;
    const int64_t duration_steps =
        options.duration_s > 0.0 ? std::llround(options.duration_s / step_s) : -1;
    const int64_t steps_per_second = std::max<int64_t>(1, std::llround(1.0 / step_s));
    const bool paced = options.rate_mode != SimOptions::RateMode::kMax;
    const double factor =
        options.rate_mode == SimOptions::RateMode::kFactor ? options.rate_factor : 1.0;

    // Pacing anchor: sim seconds run since the anchor map to wall seconds since it / factor.
    auto anchor_wall = Clock::now();
    int64_t anchor_steps = stats.steps;
    uint64_t anchor_epoch = reset_epoch;
    bool was_paused = false;
    auto next_paused_state = Clock::now();

    while (!stopping()) {
      if (duration_steps >= 0 && stats.steps >= duration_steps) break;
      // Free-running at --rate max, nothing waits between steps and a step takes ~20 us of
      // wall time: LCM is looked at every kFreeRunDrainSteps steps (one select() fewer per
      // step; a command then acts up to 4 ms of sim time later, ~0.1 ms of wall time).
      if (handlesBetweenSteps() &&
          (paced || paused || stats.steps % kFreeRunDrainSteps == 0))
        drain();
      if (stopping()) break;

      if (paused) {
        if (pending_steps > 0) {
          --pending_steps;
          stepOnce();
          continue;
        }
        const auto now = Clock::now();
        if (!was_paused || now >= next_paused_state) {
          publishSimState(*lcm, *world, status(), &stats);
          next_paused_state = now + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(kPausedSimStatePeriodS));
        }
        was_paused = true;
        waitAndDrain(kMaxWaitChunkMs);
        continue;
      }
      if (was_paused || anchor_epoch != reset_epoch) {
        // Time stood still (pause) or jumped (reset): pace from here, do not catch up.
        was_paused = false;
        anchor_wall = Clock::now();
        anchor_steps = stats.steps;
        anchor_epoch = reset_epoch;
      }

      stepOnce();
      if (progress && stats.steps % steps_per_second == 0) {
        stats.sim_time_s = static_cast<double>(stats.steps) * step_s;
        stats.wall_time_s = secondsSince(run_start);
        progress(stats);
      }

      if (paced) {
        const double sim_since_anchor = static_cast<double>(stats.steps - anchor_steps) * step_s;
        const auto target =
            anchor_wall + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(sim_since_anchor / factor));
        const auto now = Clock::now();
        if (now - target > std::chrono::duration<double>(kMaxPacingLagS)) {
          anchor_wall = now;
          anchor_steps = stats.steps;
        } else {
          // Serve commands while waiting (low latency at slow factors), in short chunks so
          // that stop() is honoured; the last sub-millisecond is slept precisely.
          while (!stopping() && !paused && anchor_epoch == reset_epoch) {
            const auto left = target - Clock::now();
            if (left <= Clock::duration::zero()) break;
            const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(left);
            if (left_ms.count() >= 2 && handlesBetweenSteps()) {
              waitAndDrain(
                  static_cast<int>(std::min<int64_t>(left_ms.count() - 1, kMaxWaitChunkMs)));
            } else {
              std::this_thread::sleep_until(
                  std::min(target, Clock::now() + std::chrono::milliseconds(kMaxWaitChunkMs)));
            }
          }
        }
      }
    }
    // Hand what the last step published to in-process subscribers before returning.
    drain();
    stats.sim_time_s = static_cast<double>(stats.steps) * step_s;
    stats.wall_time_s = secondsSince(run_start);
    if (faults) stats.faults = faults->stats().describe();
    return stats;
  }
};

// ---------------------------------------------------------------------------------------------
SimServer::SimServer(const SimOptions& options, const SimParams& params)
    : impl_(std::make_unique<Impl>(options, params, nullptr)) {}

SimServer::SimServer(const SimOptions& options, const SimParams& params, lcm::LCM* shared_lcm)
    : impl_(std::make_unique<Impl>(options, params, requireLcm(shared_lcm))) {}

SimServer::~SimServer() = default;

SimServerStats SimServer::run() {
  return impl_->run();
}

void SimServer::stop() {
  impl_->stop_requested.store(true);
}

std::atomic<bool>& SimServer::stopFlag() {
  return impl_->stop_requested;
}

void SimServer::setProgressCallback(ProgressCallback callback) {
  impl_->progress = std::move(callback);
}

}  // namespace sim
}  // namespace robust_grasp_primitive
