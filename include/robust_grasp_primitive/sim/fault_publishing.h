// grasp_sim's publishing path under --faults: what one step produced goes through a
// FaultInjector before it is put on LCM. Kept out of sim_server.cpp so that the server only
// chooses between this and publishStepOutput().
#pragma once

#include <cstdint>

#include "robust_grasp_primitive/sim/faults.h"
#include "robust_grasp_primitive/sim/sim_server.h"

namespace robust_grasp_primitive {
namespace sim {

/// As publishStepOutput(), with `faults` applied to WRIST_FT, HAND_STATE and TACTILE
/// (SIM_STATE, ground truth, is never faulted). Counts what it published in `stats`.
/// Returns the largest utime of the HAND_STATE messages published at this step, or -1 when
/// none went out (not due, dropped, held back or delayed): lockstep then does not wait, so a
/// message the controller never received cannot stall the simulator. `wrist_on_wire`, when
/// given, is updated with the WRIST_FT messages published at this step.
struct WristOnWire {
  int64_t newest_utime = -1;  ///< largest utime published (a frozen, late or held-back
                              ///< message carries an older one than its step's)
  int64_t repeats = 0;        ///< messages that repeated the largest utime (frozen, duplicated)
};
int64_t publishFaultedStepOutput(lcm::LCM& lcm, const SimWorld& world, const StepOutput& out,
                                 const SimStateStatus& status, SimServerStats* stats,
                                 FaultInjector* faults, WristOnWire* wrist_on_wire = nullptr);

}  // namespace sim
}  // namespace robust_grasp_primitive
