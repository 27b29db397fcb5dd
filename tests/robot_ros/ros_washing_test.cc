// The washing controller over the ROS 1 backend against the simulator node on a loopback
// master, compared with the same run in process (issue 11). C++20 (no ROS header here:
// RosPr2Driver hides them), so it is its own file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "core/random.h"
#include "core/trainer.h"
#include "robot/ros/ros_driver.h"
#include "robot/sim/sim_pr2.h"
#include "robot/washing/wash_controller.h"
#include "solvers/registry.h"
#include "tests/robot_ros/ros_test_driver.h"
#include "tests/robot_ros/ros_test_util.h"

namespace assistopt::robot::ros1 {
namespace {

using testing::Process;
using testing::RosTestEnv;

using testing::TestConfig;
const Pr2Model& Model() { return testing::NodeModel(); }

// A tiny model trained here on synthetic washing-layout episodes around the start pose
// (u sways a little, torques follow u): smooth predictions for the controller to optimise.
core::AutoregressiveModel SwayModel(const JointState& start, const ObjectBox& box) {
  const core::Layout layout = core::Layout::Washing();
  core::Dataset data{layout, {}};
  core::Rng rng(7);
  const auto b = box.ToArray();
  for (int e = 0; e < 8; ++e) {
    core::Episode ep;
    ep.task = "rinse";
    ep.x.setZero(30, layout.dim());
    const double phase = rng.Uniform(0, 2 * M_PI), amp = rng.Uniform(0.02, 0.08);
    for (int t = 0; t < 30; ++t) {
      const double w = amp * std::sin(0.3 * t + phase);
      for (int j = 0; j < 14; ++j) {
        ep.x(t, 24 + j) = start.position[j] + w * std::cos(j);
        ep.x(t, j) = start.effort[j] + 2.0 * w * std::sin(j + 1.0);
      }
      for (int i = 0; i < 10; ++i) ep.x(t, 14 + i) = b[i];
    }
    data.episodes.push_back(std::move(ep));
  }
  core::TrainerOptions o;
  o.hidden = 8;
  o.epochs = 20;
  o.validation_fraction = 0.0;
  o.adam.learning_rate = 1e-2;
  o.seed = 3;
  return core::Trainer(o).Train(data).model;
}

TEST(RosDriver, BackPropagatedRinseOverRosMatchesTheInProcessOne) {
  // The washing controller (full BP, nsgd, C_iter = 5) for 10 steps of a rinse, once on the
  // in-process SimPr2 and once through RosPr2Driver against the simulator node: the same
  // model, references and seed, so the difference is what ROS adds (transport, timing).
  sim::SimOptions so;
  so.seed = 3;
  so.object = "round_plate";
  so.person.enabled = false;
  sim::SimPr2 local(Model(), so);
  JointState start;
  ObjectBox box;
  ASSERT_TRUE(local.ReadJointState(&start));
  ASSERT_TRUE(local.GetObjectBox(&box));
  const core::AutoregressiveModel model = SwayModel(start, box);
  washing::WashControllerOptions co;
  co.rinse_steps = 10;
  const washing::OptimizerFactory nsgd = [] { return solvers::MakeOptimizer("nsgd"); };
  washing::SinkGeometry sink;
  sink.spout = local.sink().spout;
  sink.handle = local.sink().handle;
  washing::WashController in_process(model, co, nsgd);
  washing::PhaseReferences refs_a = in_process.MakeRinseReferences(local, sink);
  const washing::PhaseResult a = in_process.RunPhase(local, refs_a);

  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person", "--seed", "3", "--object", "round_plate"});
  std::string error;
  auto d = RosPr2Driver::Connect(Model(), TestConfig(env), &error);
  ASSERT_TRUE(d) << error << "\n--- sim log ---\n" << sim.Log();
  d->Wait(0.3);  // a box and a fresh state
  washing::WashController over_ros(model, co, nsgd);
  washing::PhaseReferences refs_b = over_ros.MakeRinseReferences(*d, sink);
  const washing::PhaseResult b = over_ros.RunPhase(*d, refs_b);

  ASSERT_EQ(a.status, washing::PhaseStatus::kCompleted);
  ASSERT_EQ(b.status, washing::PhaseStatus::kCompleted);
  ASSERT_EQ(a.steps.size(), 10u);
  ASSERT_EQ(b.steps.size(), a.steps.size());
  double u_max = 0, p_max = 0;
  for (size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_FALSE(b.steps[k].refused) << k << ": " << b.steps[k].error;
    u_max = std::max(u_max, (a.steps[k].u_sent - b.steps[k].u_sent).cwiseAbs().maxCoeff());
    p_max = std::max(p_max, std::abs(a.steps[k].p_pred - b.steps[k].p_pred));
  }
  std::cout << "BP rinse over ROS vs in-process: max |u_sent| difference " << u_max
            << " rad, max |p_pred| difference " << p_max << "\n";
  RecordProperty("bp_u_max_rad", std::to_string(u_max));
  // rad, as the initial-trajectory comparison above (start offset, state age, scheduling).
  EXPECT_LT(u_max, 0.06);
  // p_pred reads the efforts, which differ by up to 0.7 N m between the two runs (the PID
  // torques at slightly different phases; ros_driver_test): 0.10 and 0.16 measured. This
  // bound only catches a gross mismatch (a wrong or missing state); u above is the check.
  EXPECT_LT(p_max, 0.3);
  EXPECT_EQ(a.faucet_failures, b.faucet_failures);
  EXPECT_FALSE(d->stopped()) << d->stop_reason();
}

}  // namespace
}  // namespace assistopt::robot::ros1
