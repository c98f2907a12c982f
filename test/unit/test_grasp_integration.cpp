// In-process integration: the robust controller on the simulator, judged from ground truth by
// the bench's runner (lifted >= 0.10 m and held 10 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>

#include "robust_grasp_primitive/core/hand_geometry.h"
#include "robust_grasp_primitive/core/naive_controller.h"
#include "robust_grasp_primitive/sim/object_catalog.h"
#include "robust_grasp_primitive/sim/sim_world.h"
#include "robust_grasp_primitive/sim/trial.h"
#include "trial_runner.h"

namespace rgp = robust_grasp_primitive;
namespace rgs = robust_grasp_primitive::sim;
namespace rgb = robust_grasp_primitive::bench;

namespace {

/// Runs trials 0..n-1 of the bench's seed-1 protocol cell and returns how many succeeded.
int successes(const std::string& object, const std::string& condition, rgp::ControllerType c,
              int n) {
  const rgs::ObjectCatalog catalog = rgs::ObjectCatalog::builtin();
  const std::vector<rgs::ErrorCondition> conditions = rgs::paperConditions();
  const rgs::ErrorCondition* cond = rgs::findCondition(conditions, condition);
  EXPECT_NE(cond, nullptr);
  int ok = 0;
  for (int i = 0; i < n; ++i) {
    const uint64_t seed = rgb::trialSeed(1, object, condition, c, i);
    const rgs::TrialSetup setup =
        rgs::makeTrial(catalog.get(object), *cond, c, seed, rgp::HandGeometry{});
    const rgb::TrialResult r = rgb::runTrial(setup, i);
    ok += r.success ? 1 : 0;
    // Whatever happened, the controller ended with a terminal outcome and a reason.
    EXPECT_NE(r.outcome, rgp::Outcome::kRunning);
    EXPECT_FALSE(r.message.empty());
    // Never more than the goal's force was commanded (TrialConfig default: 15 N).
    EXPECT_LE(r.peak_commanded_force_n, 15.0 + 1e-9);
  }
  return ok;
}

}  // namespace

// Measured on the bench (seed 1): robust optimal succeeds in 26 of 30 trials over the ten
// objects, 2/3 on box2 and cylinder4 for trials 0..2. Requiring two of three keeps the test
// meaningful without pinning it to one trajectory.
TEST(GraspIntegration, RobustGraspsBox2InTheOptimalCondition) {
  EXPECT_GE(successes("box2", "optimal", rgp::ControllerType::kRobust, 3), 2);
}

TEST(GraspIntegration, RobustGraspsCylinder4InTheOptimalCondition) {
  EXPECT_GE(successes("cylinder4", "optimal", rgp::ControllerType::kRobust, 3), 2);
}

// On the ROS path a goal starts on the hand samples that came before its first command:
// grasp_primitive_node starts it at a tick and steps it with the hand state stamped at or
// before that tick, with the hand as it was left. After a RESET (or at start-up) the hand has
// not moved, and the naive controller takes its first strain tare from that sample. Its
// fingertip-force feedback in the preshape must stay a force the hand can give; it read about
// 690 N on a 2.32 N goal in the preemption storm, because the gauge of a finger held on its
// open stop read the 20 N m hold torque that ODE pushes into the stop.
TEST(GraspIntegration, NaiveFeedbackInThePreshapeStartingOnAnIdleHandAfterAReset) {
  const rgs::ObjectCatalog catalog = rgs::ObjectCatalog::builtin();
  rgs::SimWorld world(rgs::SimParams{}, 1);
  world.resetDefault(catalog.get("box2"), 1);
  std::optional<rgp::HandStateSample> last_hand;
  std::optional<rgp::WristFtSample> last_wrist;
  for (int i = 0; i < 500; ++i) {  // 0.5 s idle: no command since the reset
    const rgs::StepOutput s = world.step();
    if (s.hand) last_hand = s.hand;
    if (s.wrist) last_wrist = s.wrist;
  }
  rgp::GraspGoal goal;
  goal.start_pose.position_m = Eigen::Vector3d(0.0, 0.0, 0.035 + 0.05);
  goal.start_pose.orientation = Eigen::Quaterniond(0, 1, 0, 0);
  goal.max_finger_force_n = 2.32;
  goal.controller = rgp::ControllerType::kNaive;
  goal.approach_distance_m = 0.06;
  goal.pregrasp_aperture_m = 0.08;
  goal.timeout_s = 5.0;
  rgp::NaiveController naive(rgp::NaiveConfig{}, rgp::HandGeometry{});
  ASSERT_EQ(naive.start(goal, world.timeS()), "");
  const auto apply = [&](const rgp::ControllerOutput& o) {
    if (o.hand) world.setHandCommand(*o.hand);
    if (o.wrist) world.setWristCommand(*o.wrist);
  };
  rgp::SensorInputs first;  // the tick the goal starts at: the samples from before it
  first.hand = last_hand;
  first.wrist = last_wrist;
  apply(naive.step(first, world.timeS()));
  double max_force = 0.0;
  int preshape_samples = 0;
  while (naive.status().phase == "preshape" && world.timeS() < 3.0) {
    const rgs::StepOutput s = world.step();
    apply(naive.step(rgp::SensorInputs{s.wrist, s.hand, s.tactile}, world.timeS()));
    if (!s.hand) continue;
    ++preshape_samples;
    for (double f : naive.status().fingertip_force_n) max_force = std::max(max_force, f);
  }
  EXPECT_GT(preshape_samples, 20);
  // Moving the fingers in free air: a few newtons of drive torque, gauge bias and noise.
  EXPECT_LT(max_force, 15.0) << "fingertip force feedback in the preshape (goal 2.32 N)";
}
