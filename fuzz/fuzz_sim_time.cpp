// libFuzzer target: late samples and resets on the ROS side (ros/sim_time_order.h), the rules
// behind lcm_bridge's /clock (SimClock) and grasp_primitive_node's reset decision
// (ResetDetector, LateSamples). The input is a sequence of events; each is one byte (the kind)
// and a stamp: a step from the previous stamp of that kind (small, back or forward), or an
// absolute one (0, huge, the int64 range's ends). Checked after every event:
//   SimClock: now() changes only to the packet's stamp; it goes back only on a SIM_STATE
//   older than the previous SIM_STATE, or, while no SIM_STATE has been seen, on a sensor stamp
//   more than kResetJumpUs behind; wentBack() says whether the last change went back.
//   ResetDetector: kTake never for a wrench older than the newest, and makes the newest the
//   larger of the two; kLate only for an older wrench, within kResetJumpS, with the newest
//   unchanged, and while armed only for one stamped after the /clock plus kRestartWindowS;
//   kReset only armed (an older wrench near the /clock, or one far past the newest at arming)
//   or for a jump of more than kResetJumpS, makes the wrench the newest and disarms; /clock
//   going back arms it (at its stamp) or resets at once (no newest then); /clock never
//   changes the newest otherwise.
//   LateSamples: never more than its capacity; takeNewScene returns the kept samples from the
//   first stamped within kRestartWindowS of t0 on, in order, and empties it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "robust_grasp_primitive/ros/sim_time_order.h"

namespace rio = robust_grasp_primitive::ros_io;
using rgp_fuzz::Reader;

namespace {

uint16_t u16(Reader& in) {
  const uint16_t lo = in.u8();
  return static_cast<uint16_t>(lo | (static_cast<uint16_t>(in.u8()) << 8));
}

int64_t plus(int64_t a, int64_t b) {
  int64_t r;
  if (__builtin_add_overflow(a, b, &r)) return b > 0 ? INT64_MAX : INT64_MIN;
  return r;
}

int64_t nextUtime(Reader& in, int64_t previous) {
  switch (in.u8() % 6) {
    case 0:  // a small step, back or forward (reordered, delayed, duplicated, next sample)
      return plus(previous, static_cast<int8_t>(in.u8()) * 1000);
    case 1:  // a larger one (delays of seconds, resets to early times)
      return plus(previous, static_cast<int16_t>(u16(in)) * int64_t{1000});
    case 2:
      return 0;
    case 3: {
      int64_t v = 0;
      for (int i = 0; i < 8; ++i) v |= static_cast<int64_t>(in.u8()) << (8 * i);
      return v;
    }
    case 4:
      return previous;  // a repeat (frozen sensor, paused sim)
    default:
      return static_cast<int64_t>(u16(in)) * 1000;  // up to 65 s
  }
}

std::string at(int64_t utime) { return "utime " + std::to_string(utime); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Reader in(data, size);
  rio::SimClock clock;
  rio::ResetDetector detector;
  rio::LateSamples<int> late(1 + in.u8() % 8);
  int64_t sensor_u = 0, sim_state_u = 0, wrench_u = 0, clock_u = 0;
  bool have_sim_state = false, have_clock = false;
  int64_t last_sim_state = 0;
  double armed_newest = 0.0;  // the detector's newest when /clock last armed it
  int counter = 0;
  for (int events = 0; events < 256 && !in.empty(); ++events) {
    const uint8_t kind = in.u8() % 6;
    if (kind <= 1) {  // lcm_bridge: a sensor packet or a SIM_STATE
      const bool sim_state = kind == 1;
      int64_t& u = sim_state ? sim_state_u : sensor_u;
      u = nextUtime(in, u);
      const int64_t before = clock.now();
      const bool changed = sim_state ? clock.onSimState(u) : clock.onSensor(u);
      if (!have_clock) RGP_FUZZ_CHECK(changed, "the first packet did not set the clock");
      if (!changed) {
        RGP_FUZZ_CHECK(clock.now() == before, at(u));
      } else {
        RGP_FUZZ_CHECK(clock.now() == u, at(u));
        const bool back = have_clock && u < before;
        RGP_FUZZ_CHECK(clock.wentBack() == back, at(u));
        if (back && sim_state) {
          RGP_FUZZ_CHECK(have_sim_state && u < last_sim_state, at(u));
        } else if (back) {
          RGP_FUZZ_CHECK(!have_sim_state, "a sensor packet sent /clock back after a SIM_STATE");
          RGP_FUZZ_CHECK(static_cast<double>(before) - static_cast<double>(u) >
                             static_cast<double>(rio::kResetJumpUs) - 1.0,
                         at(u));
        }
      }
      // Never behind a newer packet: forward steps are always taken.
      if (!have_clock || u > before) RGP_FUZZ_CHECK(clock.now() == u, at(u));
      have_clock = true;
      if (sim_state) {
        have_sim_state = true;
        last_sim_state = u;
      }
    } else if (kind <= 3) {  // the node: a wrench, or /clock
      const bool is_clock = kind == 3;
      int64_t& u = is_clock ? clock_u : wrench_u;
      u = nextUtime(in, u);
      const double t = static_cast<double>(u) * 1e-6;
      if (!std::isfinite(t)) continue;
      const bool had = detector.haveNewest();
      const double newest = detector.newest();
      const bool armed = detector.armed();
      const double armed_clock = detector.armedClock();
      if (!is_clock) {
        const rio::ResetDetector::Wrench w = detector.onWrench(t);
        const bool older = had && t < newest - 0.5e-6;
        switch (w) {
          case rio::ResetDetector::Wrench::kTake:
            RGP_FUZZ_CHECK(!older, at(u));
            RGP_FUZZ_CHECK(detector.newest() == (had ? std::max(newest, t) : t), at(u));
            RGP_FUZZ_CHECK(detector.armed() == armed, at(u));
            break;
          case rio::ResetDetector::Wrench::kLate:
            // Armed, an older wrench is late only when it is not near the /clock it went to.
            RGP_FUZZ_CHECK(older && (!armed || t > armed_clock + rio::kRestartWindowS), at(u));
            RGP_FUZZ_CHECK(newest - t <= rio::kResetJumpS, at(u));
            RGP_FUZZ_CHECK(detector.newest() == newest, at(u));
            late.push(t, counter++);
            break;
          case rio::ResetDetector::Wrench::kReset:
            RGP_FUZZ_CHECK((armed && ((older && t <= armed_clock + rio::kRestartWindowS) ||
                                      t > armed_newest + rio::kRestartWindowS)) ||
                               (older && newest - t > rio::kResetJumpS),
                           at(u));
            RGP_FUZZ_CHECK(detector.newest() == t && !detector.armed(), at(u));
            break;
        }
      } else {
        const rio::ResetDetector::Clock c = detector.onClock(t, late.anyNewScene(t));
        if (c == rio::ResetDetector::Clock::kResetNow) {
          RGP_FUZZ_CHECK(!detector.haveNewest() && !detector.armed(), at(u));
          RGP_FUZZ_CHECK(had, at(u));
        } else if (c == rio::ResetDetector::Clock::kArmed) {
          RGP_FUZZ_CHECK(detector.armed() && had && detector.newest() == newest, at(u));
          RGP_FUZZ_CHECK(detector.armedClock() == t, at(u));
          armed_newest = newest;
        } else {
          RGP_FUZZ_CHECK(detector.haveNewest() == had && detector.armed() == armed, at(u));
          if (had) RGP_FUZZ_CHECK(detector.newest() == newest, at(u));
        }
      }
    } else {  // LateSamples: a take after a reset to t0
      const double t0 = static_cast<double>(nextUtime(in, wrench_u)) * 1e-6;
      if (!std::isfinite(t0)) continue;
      const size_t n = late.size();
      const bool any = late.anyNewScene(t0);
      const std::vector<int> taken = late.takeNewScene(t0);
      RGP_FUZZ_CHECK(late.empty(), "takeNewScene left samples");
      RGP_FUZZ_CHECK(taken.size() <= n && (any == !taken.empty()), "takeNewScene");
      for (size_t i = 1; i < taken.size(); ++i)
        RGP_FUZZ_CHECK(taken[i] > taken[i - 1], "takeNewScene out of order");
    }
    RGP_FUZZ_CHECK(late.size() <= 8, "LateSamples over its capacity");
  }
  return 0;
}
