#include "robust_grasp_primitive/sim/fault_publishing.h"

#include <algorithm>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "robust_grasp_primitive/lcm/channels.h"
#include "robust_grasp_primitive/lcm/codec.h"
#include "robust_grasp_primitive/lcm/conversions.h"

namespace robust_grasp_primitive {
namespace sim {
namespace {

template <class T>
void publishEncoded(lcm::LCM& lcm, const char* channel, const T& msg) {
  const std::vector<uint8_t> bytes = lcm_io::encode(msg);
  lcm.publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size()));
}

}  // namespace

int64_t publishFaultedStepOutput(lcm::LCM& lcm, const SimWorld& world, const StepOutput& out,
                                 const SimStateStatus& status, SimServerStats* stats,
                                 FaultInjector* faults, WristOnWire* wrist_on_wire) {
  const FaultedSamples f = faults->process(out, world.timeS());
  int64_t hand_utime = -1;
  for (const WristFtSample& w : f.wrist) {
    const rgp_lcm::wrist_ft_t m = lcm_io::toLcm(w);
    publishEncoded(lcm, lcm_io::kChannelWristFt, m);
    ++stats->published_wrist_ft;
    if (!wrist_on_wire) continue;
    if (m.utime > wrist_on_wire->newest_utime) {
      wrist_on_wire->newest_utime = m.utime;
    } else if (m.utime == wrist_on_wire->newest_utime) {
      ++wrist_on_wire->repeats;
    }
  }
  for (const HandStateSample& h : f.hand) {
    const rgp_lcm::hand_state_t m = lcm_io::toLcm(h);
    publishEncoded(lcm, lcm_io::kChannelHandState, m);
    ++stats->published_hand_state;
    hand_utime = std::max(hand_utime, m.utime);
  }
  for (const TactileFrame& t : f.tactile) {
    publishEncoded(lcm, lcm_io::kChannelTactile, lcm_io::toLcm(t));
    ++stats->published_tactile;
  }
  if (out.sim_state_due) publishSimState(lcm, world, status, stats);
  return hand_utime;
}

}  // namespace sim
}  // namespace robust_grasp_primitive
