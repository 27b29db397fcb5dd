// Micro-benchmarks of the robot hot paths (Google Benchmark; not tests).
//   assistopt_bench --benchmark_filter='Robot'
#include <benchmark/benchmark.h>

#include "core/random.h"
#include "robot/ik.h"
#include "robot/pr2_model.h"
#include "robot/sim/sim_pr2.h"
#include "robot/washing/labeller.h"

namespace assistopt {
namespace {

using robot::Arm;
using robot::ArmVector;

void BM_RobotForwardKinematics(benchmark::State& state) {
  robot::Pr2Model model({.torso_lift = 0.2});
  ArmVector q;
  q << -0.3, 0.4, -1.0, -1.2, 0.5, -0.8, 0.2;
  for (auto _ : state) benchmark::DoNotOptimize(model.ForwardKinematics(Arm::kRight, q));
}
BENCHMARK(BM_RobotForwardKinematics);

void BM_RobotGravityTorques(benchmark::State& state) {
  robot::Pr2Model model({.torso_lift = 0.2});
  ArmVector q;
  q << -0.3, 0.4, -1.0, -1.2, 0.5, -0.8, 0.2;
  for (auto _ : state) benchmark::DoNotOptimize(model.GravityTorques(Arm::kRight, q));
}
BENCHMARK(BM_RobotGravityTorques);

// IK of a random reachable pose; warm start within 0.3 rad of a solution (a 2 Hz stream),
// or from q = 0 (range(0) = 0).
void BM_RobotIk(benchmark::State& state) {
  robot::Pr2Model model({.torso_lift = 0.2});
  core::Rng rng(3);
  const auto& l = model.limits(Arm::kRight);
  std::vector<std::pair<Eigen::Isometry3d, ArmVector>> problems;
  for (int i = 0; i < 64; ++i) {
    ArmVector q, q0;
    for (int j = 0; j < 7; ++j) {
      const double lo = l.continuous[j] ? -M_PI : l.lower[j],
                   hi = l.continuous[j] ? M_PI : l.upper[j];
      q[j] = rng.Uniform(lo, hi);
      q0[j] = state.range(0) ? std::clamp(q[j] + rng.Uniform(-0.3, 0.3), lo, hi) : 0.0;
    }
    problems.emplace_back(model.ForwardKinematics(Arm::kRight, q), q0);
  }
  size_t i = 0;
  int failures = 0;
  for (auto _ : state) {
    const auto& [target, q0] = problems[i++ % problems.size()];
    const robot::IkResult r = robot::SolveIk(model, Arm::kRight, target, q0);
    failures += !r.ok();
    benchmark::DoNotOptimize(r.q);
  }
  state.counters["failures"] = failures;
}
BENCHMARK(BM_RobotIk)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// Physics steps of the washing scene per second, with the faucet running (range(0) = 1)
// or not; includes control, grasp, contacts, water rays, the person and publishing.
void BM_RobotSimStep(benchmark::State& state) {
  robot::Pr2Model model({.torso_lift = 0.2});
  robot::sim::SimOptions o;
  o.person.enabled = false;
  robot::sim::SimPr2 sim(model, o);
  if (state.range(0)) {
    // Put the left hand at the handle and open the water.
    robot::JointState s;
    sim.ReadJointState(&s);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = sim.sink().handle;
    const robot::IkResult r = robot::SolveIk(model, Arm::kLeft, t, s.arm_position(Arm::kLeft));
    if (!sim.CommandArm(Arm::kLeft, r.q, 2.0).accepted) state.SkipWithError("command refused");
    sim.Wait(2.5);
    if (!sim.SetFaucet(true)) state.SkipWithError("faucet did not open");
  }
  for (auto _ : state) sim.Step();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RobotSimStep)->Arg(0)->Arg(1);

// A 150-step scrub-length trace with K efforts per step (random-walk commands, noisy efforts:
// the labeller's cost does not depend on what the numbers mean).
robot::washing::EffortTrace BenchTrace(int samples, uint64_t seed) {
  core::Rng rng(seed);
  robot::washing::EffortTrace t;
  const int n = 150;
  t.command.resize(n, 14);
  t.position.resize(n, 14);
  t.effort.resize(n, 14);
  if (samples > 1) t.sampled_effort.resize(n, 14 * samples);
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Constant(14, 0.1);
  for (int k = 0; k < n; ++k) {
    t.time.push_back(0.5 * (k + 1));
    for (int j = 0; j < 14; ++j) c[j] += rng.Normal(0, 0.02);
    t.command.row(k) = c;
    for (int j = 0; j < 14; ++j) t.position(k, j) = c[j] + rng.Normal(0, 0.002);
    // Efforts of samples 1..K; the last is the step's own.
    for (int i = 0; i < 14 * samples; ++i) {
      const double v = rng.Normal(0, 3);
      if (samples > 1) t.sampled_effort(k, i) = v;
      if (i >= 14 * (samples - 1)) t.effort(k, i - 14 * (samples - 1)) = v;
    }
  }
  t.start_position = t.position.row(0).transpose();
  return t;
}

robot::washing::RobustLabellerOptions BenchLabellerOptions(int samples) {
  robot::washing::RobustLabellerOptions o;  // the paper config's channels
  o.force.enabled = true;
  o.settle_error = 0.2;
  o.sample_rule.samples = samples;
  return o;
}

// Calibrating the robust labeller on 90 person-off scrubs (the paper config's count), with
// range(0) efforts per step (1: the 2 Hz rule; 10: the sampled rule).
void BM_RobotCalibrateLabeller(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  robot::Pr2Model model({.torso_lift = 0.2});
  std::vector<robot::washing::EffortTrace> traces;
  for (int i = 0; i < 90; ++i) traces.push_back(BenchTrace(samples, 100 + i));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        robot::washing::CalibrateRobustLabeller(traces, model, BenchLabellerOptions(samples)));
}
BENCHMARK(BM_RobotCalibrateLabeller)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond);

// Labelling one 150-step scrub with a calibrated labeller.
void BM_RobotLabelRobust(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  robot::Pr2Model model({.torso_lift = 0.2});
  std::vector<robot::washing::EffortTrace> traces;
  for (int i = 0; i < 20; ++i) traces.push_back(BenchTrace(samples, 100 + i));
  const robot::washing::RobustLabellerModel lab =
      robot::washing::CalibrateRobustLabeller(traces, model, BenchLabellerOptions(samples));
  const robot::washing::EffortTrace trace = BenchTrace(samples, 7);
  for (auto _ : state) benchmark::DoNotOptimize(robot::washing::LabelRobust(trace, lab, model));
}
BENCHMARK(BM_RobotLabelRobust)->Arg(1)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace assistopt
