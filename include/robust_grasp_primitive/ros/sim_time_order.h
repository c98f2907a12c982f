// Sim time going back on the ROS side: a late sample, or a simulator reset? Plain C++ (no ROS),
// used by lcm_bridge (/clock) and grasp_primitive_node (its sensor callbacks), tested without a
// master (test/unit/test_sim_time_order.cpp). docs/hardening.md, "Late samples and resets",
// gives the reasons for these rules.
//
// A stamp older than the newest one of its stream is usually not a reset. It is a reordered or
// delayed message, a duplicate of a late one, or a frozen sensor that repeats its old stamp
// (grasp_sim --faults reorder / delay / duplicate / freeze; a busy driver or network). A reset
// restarts every stream at 0 at once, and grasp_sim says so on SIM_STATE, its own clock. That
// stream is never faulted and is published in order, and the sim publishes one at each RESET
// before any sample of the new scene. So:
//   - lcm_bridge's /clock (SimClock) moves forward with every stream and goes back only when
//     SIM_STATE does;
//   - the node (ResetDetector) takes a reset only when /clock goes back, and then only from
//     the first wrench older than its clock and stamped near the /clock (a late wrench of the
//     old scene can arrive after /clock: it is dropped); the other streams drop their samples
//     from before the reset that arrive after it (StreamRestart);
//   - with no such sign, a stamp more than kResetJumpS behind the newest is also a reset.
//     Nothing that late belongs to the running scene; grasp_sim delays a message by at most
//     10 s. This is for a source without SIM_STATE or a node without /clock.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

namespace robust_grasp_primitive {
namespace ros_io {

/// A sensor stamp this far behind the newest one is a reset even without /clock or SIM_STATE
/// going back (s).
constexpr double kResetJumpS = 20.0;
constexpr int64_t kResetJumpUs = 20000000;
/// After /clock went back to t, the new scene's first samples are stamped within this of t
/// (the first wrench comes one 1 ms step after a reset, the first tactile frame 20 ms after).
/// Samples later than that, arriving after the reset, are from the scene before it (s).
constexpr double kRestartWindowS = 0.1;

/// lcm_bridge's /clock: the newest stamp of any stream. A sensor packet never sends it back.
/// A late, reordered or duplicated packet, or a frozen sensor's old stamp, is time that has
/// passed already. It goes back when SIM_STATE (the sim's own clock) goes back, i.e. on a
/// RESET, or, if no SIM_STATE has been seen, when a sensor stamp is more than kResetJumpS
/// behind.
class SimClock {
 public:
  /// A sensor packet (WRIST_FT, HAND_STATE, TACTILE) stamped `utime`. True if now() changed.
  bool onSensor(int64_t utime) {
    if (!have_ || utime > now_) return set(utime, false);
    // now_ - utime without overflow (utime < now_ here; any int64 can come off the wire)
    if (!have_sim_state_ &&
        static_cast<uint64_t>(now_) - static_cast<uint64_t>(utime) > static_cast<uint64_t>(kResetJumpUs))
      return set(utime, true);
    return false;
  }
  /// A SIM_STATE stamped `utime`. True if now() changed.
  bool onSimState(int64_t utime) {
    const bool back = have_sim_state_ && utime < last_sim_state_;
    have_sim_state_ = true;
    last_sim_state_ = utime;
    if (back) return set(utime, true);
    if (!have_ || utime > now_) return set(utime, false);
    return false;
  }
  /// Sim time (us); -1 before the first packet.
  int64_t now() const { return have_ ? now_ : -1; }
  /// Whether the last change of now() was a step back (a reset).
  bool wentBack() const { return went_back_; }

 private:
  bool set(int64_t utime, bool back) {
    have_ = true;
    now_ = utime;
    went_back_ = back;
    return true;
  }
  bool have_ = false;
  int64_t now_ = 0;
  int64_t last_sim_state_ = -1;
  bool have_sim_state_ = false;
  bool went_back_ = false;
};

/// grasp_primitive_node: is a wrench stamped before the newest one late (drop it), or the
/// first of a new scene (reset)? The wrench is the node's clock, so the decision is taken on
/// it. The other streams only drop their older samples, and keep them (LateSamples) for a
/// reset that their own stream reported first.
class ResetDetector {
 public:
  enum class Wrench { kTake, kLate, kReset };
  enum class Clock { kNothing, kArmed, kResetNow };

  /// A wrench stamped `t` arrived. kTake: newer than or as new as the newest (a repeat: the
  /// node counts those). kLate: older, drop it. kReset: a reset, and `t` starts the new scene.
  ///
  /// Armed (/clock went back to c): the new scene starts at the first wrench that is older
  /// than the newest and stamped within kRestartWindowS of c, or at one far newer than the
  /// old scene's newest. An older wrench stamped later than that is the old scene's, late
  /// (reordered or delayed before the reset, it arrived after /clock): it is dropped like any
  /// late one. Taking it for the new scene's first would make the node drop every wrench of
  /// the new scene as older than it, until the new scene's time passed the old one's.
  Wrench onWrench(double t) {
    const bool older = have_newest_ && t < newest_ - kEps;
    if (armed_ && ((older && t <= armed_clock_ + kRestartWindowS) ||
                   t > armed_newest_ + kRestartWindowS))
      return restart(t);  // older: the new scene; far newer: a new scene already past the old
    if (older) {
      if (newest_ - t > kResetJumpS) {
        // The /clock going back for it, if any comes, is not a second one; armed, it came.
        jump_reset_ = !armed_;
        return restart(t);
      }
      return Wrench::kLate;
    }
    newest_ = have_newest_ ? std::max(newest_, t) : t;
    have_newest_ = true;
    return Wrench::kTake;
  }

  /// /clock said `t`. `new_scene_waiting`: some wrench dropped as late since the last one
  /// taken is stamped within kRestartWindowS of `t`. Then the new scene's first wrenches came
  /// before /clock (they travel on another connection), and the reset is now (kResetNow: the
  /// caller resets and replays them). Otherwise kArmed: the first wrench older than the node's
  /// clock starts the new scene. Any wrench still on its way from before the reset is newer
  /// than the clock and is ticked as the old scene's.
  Clock onClock(double t, bool new_scene_waiting) {
    const bool back = have_clock_ && t < clock_ - kEps;
    clock_ = t;
    have_clock_ = true;
    if (!back) return Clock::kNothing;
    if (jump_reset_) {  // the large-jump rule already took this reset
      jump_reset_ = false;
      return Clock::kNothing;
    }
    if (!have_newest_) return Clock::kNothing;
    if (new_scene_waiting) {
      have_newest_ = false;
      armed_ = false;
      return Clock::kResetNow;
    }
    armed_ = true;
    armed_newest_ = newest_;
    armed_clock_ = t;
    return Clock::kArmed;
  }

  bool armed() const { return armed_; }
  /// Armed: the /clock stamp it went back to.
  double armedClock() const { return armed_clock_; }
  bool haveNewest() const { return have_newest_; }
  double newest() const { return newest_; }

 private:
  static constexpr double kEps = 0.5e-6;  // stamps are whole microseconds
  Wrench restart(double t) {
    armed_ = false;
    newest_ = t;
    have_newest_ = true;
    return Wrench::kReset;
  }
  bool have_newest_ = false;
  double newest_ = 0.0;
  bool have_clock_ = false;
  double clock_ = 0.0;
  bool armed_ = false;
  double armed_newest_ = 0.0;
  double armed_clock_ = 0.0;
  bool jump_reset_ = false;
};

/// grasp_primitive_node, after a reset it has taken (at sim time t0): one of its other sensor
/// streams (joint states, hand/status, tactile). Each travels on its own connection, so samples
/// of the old scene can still arrive after the wrench or /clock that told the node of the
/// reset. They are newer than any of the new scene, and taken they would make the stream drop
/// its new scene's samples as late until the new scene's time passed them. A connection is in
/// order: all of a stream's old-scene samples come before its first new-scene one. So until
/// that one (stamped at or before t0 + kRestartWindowS) has come, a later stamp is from before
/// the reset; unless the node's clock (its newest wrench) is within kRestartWindowS of it: then
/// the stream's first samples of the new scene were lost, and this one is taken.
class StreamRestart {
 public:
  void onReset(double t0) {
    waiting_ = true;
    t0_ = t0;
  }
  /// A sample stamped `t`, the node's clock at `now`: true if it is from before the reset
  /// (drop it). The first false ends the wait.
  bool fromOldScene(double t, double now) {
    if (!waiting_) return false;
    if (t <= t0_ + kRestartWindowS || t <= now + kRestartWindowS) {
      waiting_ = false;
      return false;
    }
    return true;
  }
  bool waiting() const { return waiting_; }
  double resetAt() const { return t0_; }

 private:
  bool waiting_ = false;
  double t0_ = 0.0;
};

/// The samples of one stream dropped as late since the last one taken, kept in arrival order
/// (at most `capacity`) in case a reset shows they were the new scene's.
template <class T>
class LateSamples {
 public:
  explicit LateSamples(size_t capacity) : capacity_(capacity) {}
  void push(double t, T sample) {
    if (capacity_ == 0) return;
    if (q_.size() >= capacity_) q_.pop_front();
    q_.emplace_back(t, std::move(sample));
  }
  void clear() { q_.clear(); }
  bool empty() const { return q_.empty(); }
  size_t size() const { return q_.size(); }
  /// Whether one is stamped at or before `t0` + kRestartWindowS.
  bool anyNewScene(double t0) const {
    return std::any_of(q_.begin(), q_.end(),
                       [&](const auto& e) { return e.first <= t0 + kRestartWindowS; });
  }
  /// After a reset to `t0`: the samples from the first one of the new scene (stamped at or
  /// before t0 + kRestartWindowS) on, in arrival order. Those before it are from the old
  /// scene. Empties the list.
  std::vector<T> takeNewScene(double t0) {
    std::vector<T> out;
    auto it = std::find_if(q_.begin(), q_.end(),
                           [&](const auto& e) { return e.first <= t0 + kRestartWindowS; });
    for (; it != q_.end(); ++it) out.push_back(std::move(it->second));
    q_.clear();
    return out;
  }

 private:
  size_t capacity_;
  std::deque<std::pair<double, T>> q_;
};

}  // namespace ros_io
}  // namespace robust_grasp_primitive
