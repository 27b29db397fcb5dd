// Micro-benchmarks of the core hot paths (Google Benchmark; not tests).
//   assistopt_bench --benchmark_filter='Model|Training|Control'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "core/controller.h"
#include "core/inference_lstm.h"
#include "core/lstm.h"
#include "core/model.h"
#include "core/random.h"
#include "core/trainer.h"
#include "solvers/registry.h"

namespace assistopt {
namespace {

core::Layout LayoutForDim(int dim) {
  return dim == 39 ? core::Layout::Washing() : core::Layout::Toy2d();
}

core::AutoregressiveModel MakeModel(int dim, int hidden = 39) {
  const core::Layout layout = LayoutForDim(dim);
  return core::AutoregressiveModel(layout, core::Normalizer(layout.dim()), hidden, 1);
}

// One LSTM step with its head from a stored state (x dim 39 = washing, 7 = toy; hidden 39).
void BM_ModelStep(benchmark::State& state) {
  const core::AutoregressiveModel model = MakeModel(static_cast<int>(state.range(0)));
  core::Rng rng(2);
  Eigen::VectorXd x(model.dim()), y(model.dim());
  for (int i = 0; i < model.dim(); ++i) x[i] = rng.Normal();
  core::LstmState a = model.InitialState(), b = model.InitialState();
  for (auto _ : state) {
    core::LstmStep(model.weights(), x, a, &b, &y);
    std::swap(a, b);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_ModelStep)->Arg(39)->Arg(7);

// The same step on the float inference path (core/inference_lstm.h), state kept in float;
// range(1): the kernel (0 = the fastest available, 1 = AVX2, 2 = Eigen's products).
void BM_ModelStepFloat(benchmark::State& state) {
  const core::AutoregressiveModel model = MakeModel(static_cast<int>(state.range(0)));
  const core::InferenceKernel wanted[] = {
      core::InferenceKernel::kAuto, core::InferenceKernel::kAvx2, core::InferenceKernel::kEigen};
  const auto available = core::InferenceLstm::AvailableKernels();
  const core::InferenceKernel kernel = wanted[state.range(1)];
  if (kernel != core::InferenceKernel::kAuto &&
      std::find(available.begin(), available.end(), kernel) == available.end()) {
    state.SkipWithError("kernel not available on this CPU");
    return;
  }
  const core::InferenceLstm fast(model.weights(), kernel);
  core::Rng rng(2);
  Eigen::VectorXf x(model.dim()), y(model.dim());
  for (int i = 0; i < model.dim(); ++i) x[i] = static_cast<float>(rng.Normal());
  core::FloatLstmState a = fast.InitialState(), b = fast.InitialState();
  for (auto _ : state) {
    fast.Step(a, x, &b, &y);
    std::swap(a, b);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetLabel(core::ToString(fast.kernel()));
}
BENCHMARK(BM_ModelStepFloat)
    ->ArgNames({"dim", "kernel"})
    ->Args({39, 0})
    ->Args({7, 0})
    ->Args({39, 1})
    ->Args({39, 2});

// Forward + backward + Adam on a batch of 4 episodes of T = 150 steps, 39 dims, in the
// default float pass (the committed models' bits) or Precision::kFloatFast.
void TrainingStep(benchmark::State& state, core::Precision precision) {
  core::AutoregressiveModel model = MakeModel(39);
  core::Rng rng(3);
  std::vector<core::StepMatrix> episodes(4, core::StepMatrix(150, 39));
  for (auto& e : episodes) {
    for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = rng.Normal();
    for (int t = 0; t < 150; ++t) e(t, 38) = rng.Uniform() < 0.2;
  }
  std::vector<const core::StepMatrix*> batch = {&episodes[0], &episodes[1], &episodes[2],
                                                &episodes[3]};
  core::TrainerOptions options;
  options.precision = precision;
  core::BatchTrainer trainer(&model, options);
  for (auto _ : state) benchmark::DoNotOptimize(trainer.Step(batch, nullptr).total);
}
void BM_TrainingStep(benchmark::State& state) { TrainingStep(state, core::Precision::kFloat); }
void BM_TrainingStepFast(benchmark::State& state) {
  TrainingStep(state, core::Precision::kFloatFast);
}
BENCHMARK(BM_TrainingStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrainingStepFast)->Unit(benchmark::kMicrosecond);

// The batched trainer of issue 13: K independent models (one per training seed) stepped one after
// the other (lockstep 0) or in lockstep, time step by time step (BatchTrainer::StepLockstep; the
// same bits per model). Time per iteration covers all K models' steps. range: dim (39 washing,
// 7 toy), T (150 washing; 60 about the toy's longest episode in a batch), K, lockstep.
void BM_TrainingStepModels(benchmark::State& state) {
  const int dim = static_cast<int>(state.range(0)), steps = static_cast<int>(state.range(1));
  const int k_models = static_cast<int>(state.range(2));
  const bool lockstep = state.range(3) != 0;
  core::Rng rng(3);
  std::vector<core::StepMatrix> episodes(4, core::StepMatrix(steps, dim));
  for (auto& e : episodes) {
    for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = rng.Normal();
    for (int t = 0; t < steps; ++t) e(t, dim - 1) = rng.Uniform() < 0.2;
  }
  const std::vector<const core::StepMatrix*> batch = {&episodes[0], &episodes[1], &episodes[2],
                                                      &episodes[3]};
  std::vector<core::AutoregressiveModel> models;
  for (int k = 0; k < k_models; ++k) {
    const core::Layout layout = LayoutForDim(dim);
    models.emplace_back(layout, core::Normalizer(layout.dim()), 39, 1 + k);
  }
  std::vector<std::unique_ptr<core::BatchTrainer>> owned;
  std::vector<core::BatchTrainer*> trainers;
  for (auto& m : models) {
    owned.push_back(std::make_unique<core::BatchTrainer>(&m, core::TrainerOptions{}));
    trainers.push_back(owned.back().get());
  }
  const std::vector<std::vector<const core::StepMatrix*>> batches(k_models, batch);
  const std::vector<core::Rng*> rngs(k_models, nullptr);
  for (auto _ : state) {
    if (lockstep) {
      benchmark::DoNotOptimize(core::BatchTrainer::StepLockstep(trainers, batches, rngs));
    } else {
      for (core::BatchTrainer* t : trainers)
        benchmark::DoNotOptimize(t->Step(batch, nullptr).total);
    }
  }
}
BENCHMARK(BM_TrainingStepModels)
    ->ArgNames({"dim", "T", "K", "lockstep"})
    ->ArgsProduct({{39}, {150}, {1, 2, 4}, {0, 1}})
    ->ArgsProduct({{7}, {60}, {1, 2, 4}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// One control step (Algorithm 2: 5 normalised-gradient iterations plus the
// prediction at the chosen u) after a history of range(0) committed steps.
// The control step with the objective's pass in double (the default) or float.
void ControlStep(benchmark::State& state, bool float_pass) {
  const core::AutoregressiveModel model = MakeModel(39);
  const core::Layout& layout = model.layout();
  auto nsgd = solvers::MakeOptimizer("nsgd");
  core::ControllerOptions options;
  options.budget.max_iterations = 5;
  options.objective.horizon = static_cast<int>(state.range(1));
  options.objective.float_pass = float_pass;
  core::Box box{Eigen::VectorXd::Constant(14, -2.0), Eigen::VectorXd::Constant(14, 2.0)};
  core::Controller controller(model, box, options, nsgd.get());
  controller.Reset(Eigen::VectorXd::Zero(14));
  core::Rng rng(4);
  Eigen::VectorXd s(layout.s_dim());
  for (int t = 0; t < state.range(0); ++t) {
    for (int i = 0; i < s.size(); ++i) s[i] = rng.Normal();
    controller.Commit(s, Eigen::VectorXd::Zero(14));
  }
  core::ControlReferences refs = core::ControlReferences::None(layout);
  refs.u.setConstant(0.5);
  refs.u_mask.setConstant(true);
  refs.s_mask.tail(10).setConstant(true);
  for (auto _ : state) benchmark::DoNotOptimize(controller.Decide(s, refs).p_pred);
}
void BM_ControlStep(benchmark::State& state) { ControlStep(state, false); }
void BM_ControlStepFloat(benchmark::State& state) { ControlStep(state, true); }
BENCHMARK(BM_ControlStep)
    ->ArgNames({"history", "H"})
    ->Args({1, 1})
    ->Args({50, 1})
    ->Args({150, 1})
    ->Args({200, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ControlStepFloat)
    ->ArgNames({"history", "H"})
    ->Args({1, 1})
    ->Args({200, 1})
    ->Unit(benchmark::kMicrosecond);

// One value + gradient of the control objective (what each nsgd iteration pays), the double
// (arg 0) or the float (arg 1) pass, with the control step's references: the solver's and the
// controller's share of BM_ControlStep is the rest.
void BM_ObjectiveEvaluate(benchmark::State& state) {
  const core::AutoregressiveModel model = MakeModel(39);
  const core::Layout& layout = model.layout();
  core::ControlObjectiveOptions options;
  options.float_pass = state.range(0) == 1;
  core::ControlObjective objective(model, options);
  core::Rng rng(4);
  Eigen::VectorXd s(layout.s_dim());
  for (int i = 0; i < s.size(); ++i) s[i] = rng.Normal();
  core::ControlReferences refs = core::ControlReferences::None(layout);
  refs.u.setConstant(0.5);
  refs.u_mask.setConstant(true);
  refs.s_mask.tail(10).setConstant(true);
  objective.Reset(model.InitialState(), s, 0.0, refs);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(14), g(14);
  double cost = 0.0;
  for (auto _ : state) {
    u[0] += 1e-3;  // a new point each time (the objective caches the last one)
    objective.Evaluate(u.data(), &cost, g.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_ObjectiveEvaluate)->ArgName("float")->Arg(0)->Arg(1);

}  // namespace
}  // namespace assistopt
