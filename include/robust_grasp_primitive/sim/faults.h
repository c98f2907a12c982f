// Fault injection between the sensor models and whoever reads them (grasp_sim's LCM publishing,
// grasp_bench's in-process controller). No ROS, no LCM: samples in, samples out.
//
// Spec grammar (docs/fault_injection.md has the long form). Clauses separated by ';', blanks
// around tokens ignored:
//
//   drop=P@CHANS          drop each message with probability P (0..1)
//   duplicate=P@CHANS     deliver a message twice (back to back) with probability P
//   reorder=P@CHANS       with probability P hold a message back and deliver it right after
//                         the channel's next message (swapped with the next)
//   delay=SEC[:P]@CHANS   deliver a message SEC seconds late (all of them, or a fraction P)
//   freeze=CHANS@T[:stop] from sim time T the stream repeats its last sample before T with
//                         that sample's OLD timestamp, at the stream's rate (a hung driver);
//                         with :stop it publishes nothing instead (a dead driver)
//   saturate=FINGERS[@NM] strain gauges of FINGERS (f1,f2,f3 or *) read at most +-NM N m;
//                         without @NM pinned at the 12-bit rail (4095 counts, full scale)
//   ft_drift=RATE[:linear|:walk]  F/T force bias drift, N/s: linear (default) along a fixed
//                         random direction, |drift| = RATE * t; walk: a random walk of
//                         RMS RATE * sqrt(t) per force axis
//
//   CHANS = NAME[,NAME...] or * ; NAME = wrist_ft | hand_state | tactile
//
// Message faults of one kind given twice for the same channel: the later clause wins.
// Every random draw comes from the seed given to the injector: same seed + same spec gives
// the same faults. Each channel has its own random stream, so adding a fault on one channel
// does not change which messages of another channel are hit.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "robust_grasp_primitive/core/grasp_controller.h"
#include "robust_grasp_primitive/core/types.h"
#include "robust_grasp_primitive/sim/sim_params.h"
#include "robust_grasp_primitive/sim/sim_world.h"

namespace robust_grasp_primitive {
namespace sim {

/// The sensor streams faults can be applied to (SIM_STATE is ground truth: never faulted).
enum class FaultChannel : int { kWristFt = 0, kHandState = 1, kTactile = 2 };
constexpr int kNumFaultChannels = 3;
/// wrist_ft, hand_state, tactile: the names used in specs.
const char* faultChannelName(int channel);

struct ChannelFaults {
  double drop = 0.0;            ///< probability per message
  double duplicate = 0.0;       ///< probability per message
  double reorder = 0.0;         ///< probability per message
  double delay_s = 0.0;         ///< added latency of a delayed message (0 = none)
  double delay_fraction = 1.0;  ///< fraction of messages delayed (when delay_s > 0)
  double freeze_at_s = -1.0;    ///< sim time the stream freezes; < 0 = never
  bool freeze_stop = false;     ///< frozen stream stops instead of repeating its old sample
};

struct FaultSpec {
  enum class DriftMode { kLinear, kWalk };

  std::array<ChannelFaults, kNumFaultChannels> channels{};
  std::array<bool, kNumFingers> saturate{};  ///< finger's strain gauge saturated
  /// > 0: |reading| clipped here (N m); 0: pinned at the 12-bit rail.
  std::array<double, kNumFingers> saturate_nm{};
  double ft_drift_n_s = 0.0;
  DriftMode ft_drift_mode = DriftMode::kLinear;
  std::string text;  ///< the spec as given (for reports)

  /// No fault at all: the injector passes every sample through untouched.
  bool empty() const;
  /// A canonical one-line description of every fault in force ("none" when empty).
  std::string describe() const;
};

/// Parses `text` into *out. Returns "" on success, else one line naming the bad clause and
/// what is wrong with it; *out is untouched on error. An empty text is the empty spec.
std::string parseFaultSpec(const std::string& text, FaultSpec* out);

/// Grammar summary for --help texts (several lines, each indented by `indent`).
std::string faultSpecHelp(const std::string& indent);

/// What the injector did, per channel (index = FaultChannel).
struct FaultStats {
  std::array<int64_t, kNumFaultChannels> produced{};   ///< samples the sensors produced
  std::array<int64_t, kNumFaultChannels> delivered{};  ///< messages handed on (copies too)
  std::array<int64_t, kNumFaultChannels> dropped{};
  std::array<int64_t, kNumFaultChannels> duplicated{};
  std::array<int64_t, kNumFaultChannels> reordered{};
  std::array<int64_t, kNumFaultChannels> delayed{};
  std::array<int64_t, kNumFaultChannels> frozen{};  ///< samples replaced or suppressed by freeze
  int64_t saturated = 0;                            ///< HAND_STATE samples with a clipped gauge
  std::string describe() const;
};

/// The messages that arrive at one tick, in arrival order per channel.
struct FaultedSamples {
  std::vector<WristFtSample> wrist;
  std::vector<HandStateSample> hand;
  std::vector<TactileFrame> tactile;
  std::size_t maxPerChannel() const;
  /// As the controller ticks: one SensorInputs per round, round k carrying the k-th arrival of
  /// each channel (a duplicated or released reordered message needs a second round). Always
  /// at least one (possibly empty) round, so the controller ticks even when all was dropped.
  std::vector<SensorInputs> controllerRounds() const;
};

/// Applies a FaultSpec to the samples a SimWorld produces, tick by tick.
///
/// Order: sensor-level faults first (freeze, saturate, drift: they change what the sensor
/// reports), then message-level faults (drop, duplicate, reorder, delay: they change what
/// arrives and when). Call process() once per physics step with that step's output and its
/// sim time; it returns what arrives at that time.
class FaultInjector {
 public:
  FaultInjector(const FaultSpec& spec, const SensorParams& sensors, uint64_t seed);
  /// Forgets queued and frozen samples and reseeds (on a sim RESET: time starts again).
  void reset(uint64_t seed);
  const FaultSpec& spec() const { return spec_; }
  const FaultStats& stats() const { return stats_; }

  FaultedSamples process(const StepOutput& produced, double time_s);

 private:
  template <class Sample>
  struct Stream {
    std::mt19937_64 rng;
    bool have_last = false;
    Sample last;           ///< last sample produced before the freeze
    bool frozen = false;   ///< freeze started (last is what it repeats)
    bool holding = false;  ///< a reordered sample waits for the next one
    Sample held;
    std::deque<std::pair<double, Sample>> queue;  ///< (arrival time, sample), arrival order
  };

  template <class Sample>
  void processStream(int channel, Stream<Sample>& s, const Sample* produced, double time_s,
                     std::vector<Sample>* out);
  double unit(std::mt19937_64& rng);
  void saturate(HandStateSample* h);
  void drift(WristFtSample* w);

  FaultSpec spec_;
  SensorParams sensors_;
  FaultStats stats_;
  Stream<WristFtSample> wrist_;
  Stream<HandStateSample> hand_;
  Stream<TactileFrame> tactile_;
  std::mt19937_64 drift_rng_;
  Eigen::Vector3d drift_direction_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d walk_n_ = Eigen::Vector3d::Zero();
  double last_wrist_time_s_ = -1.0;
};

}  // namespace sim
}  // namespace robust_grasp_primitive
