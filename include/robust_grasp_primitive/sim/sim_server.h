// grasp_sim's LCM front end: publishes the sensor streams at their rates, takes commands,
// paces the simulation (realtime, max, factor) and implements lockstep. No ROS.
//
// Threading: a SimServer is driven by one thread, the one calling run(). Every LCM handler it
// subscribes runs in that thread (inside run()'s handleTimeout calls), so the world is never
// touched concurrently. Only stop() / stopFlag() may be used from other threads or signal
// handlers.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "robust_grasp_primitive/sim/object_catalog.h"
#include "robust_grasp_primitive/sim/sim_options.h"
#include "robust_grasp_primitive/sim/sim_params.h"
#include "robust_grasp_primitive/sim/sim_world.h"

namespace lcm {
class LCM;
}

namespace robust_grasp_primitive {
namespace sim {

/// grasp_sim --rate max without --lockstep: steps between two looks at the command channels
/// (every step at other rates, and in lockstep only in its waits).
constexpr int64_t kFreeRunDrainSteps = 5;

struct SimServerStats {
  int64_t steps = 0;  ///< physics steps run by this server (all resets together)
  int64_t published_wrist_ft = 0;
  int64_t published_hand_state = 0;
  int64_t published_tactile = 0;
  int64_t published_sim_state = 0;
  int64_t malformed_commands = 0;  ///< packets that did not decode (dropped)
  int64_t rejected_commands = 0;   ///< decoded but refused (non-finite, unknown object, ...)
  int64_t lockstep_timeouts = 0;
  int64_t lockstep_waits = 0;    ///< lockstep waits for a command (one per control period)
  double lockstep_wait_s = 0.0;  ///< steady_clock seconds spent in them (the round trip)
  double sim_time_s = 0.0;   ///< simulated seconds run (steps x step; all resets together)
  double wall_time_s = 0.0;  ///< steady_clock seconds spent in run()
  std::string faults;       ///< --faults: what the injector did (FaultStats::describe)
};

class SimServer {
 public:
  /// Called by run() once per simulated second (e.g. for --verbose), in run()'s thread.
  using ProgressCallback = std::function<void(const SimServerStats&)>;

  /// Opens its own LCM instance at options.lcm_url.
  /// Throws ConfigError (unknown object, bad objects file) or std::runtime_error (LCM could not
  /// be opened: the message says how to add a multicast route).
  SimServer(const SimOptions& options, const SimParams& params);
  /// Uses `shared_lcm` (not owned; it must outlive the server) and ignores options.lcm_url.
  /// memq:// queues are per LCM instance, so an in-process peer (a test, a benchmark) has to
  /// share the server's instance to hear it. The server's handlers are unsubscribed on
  /// destruction; the peer's handlers are dispatched in run()'s thread while run() is active.
  SimServer(const SimOptions& options, const SimParams& params, lcm::LCM* shared_lcm);
  ~SimServer();
  SimServer(const SimServer&) = delete;
  SimServer& operator=(const SimServer&) = delete;

  /// Runs until options.duration_s of sim time has passed (0 = forever) or stop() is called.
  SimServerStats run();
  /// Async-signal-safe: asks run() to return after the current step (or wait).
  void stop();
  /// Stop flag that a signal handler may set.
  std::atomic<bool>& stopFlag();
  /// Set before run().
  void setProgressCallback(ProgressCallback callback);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Status carried by SIM_STATE besides the ground truth.
struct SimStateStatus {
  bool paused = false;
  bool lockstep = false;
  int64_t malformed_commands = 0;
  int64_t rejected_commands = 0;
  int64_t lockstep_timeouts = 0;
};

/// Encodes and publishes what one step produced (WRIST_FT, HAND_STATE, TACTILE when present,
/// SIM_STATE when due) exactly as grasp_sim does, and counts it in `stats`. Exposed so that
/// sim_bench measures the server's own publishing path. Returns the utime of the HAND_STATE
/// published, or -1 when none was due.
int64_t publishStepOutput(lcm::LCM& lcm, const SimWorld& world, const StepOutput& out,
                          const SimStateStatus& status, SimServerStats* stats);
/// Publishes one SIM_STATE from world.groundTruth() and counts it in `stats`.
void publishSimState(lcm::LCM& lcm, const SimWorld& world, const SimStateStatus& status,
                     SimServerStats* stats);

}  // namespace sim
}  // namespace robust_grasp_primitive
