// Models trained per minute on the toy data (issue 13): one model per core (Trainer::Train on
// each of the 2 threads in turn) against the batched trainer (TrainInLockstep: each thread
// trains its models with their steps in lockstep). The same models either way, bit for bit.
//   assistopt_bench --benchmark_filter=TrainToyModels
#include <benchmark/benchmark.h>

#include <vector>

#include "core/parallel_for.h"
#include "core/trainer.h"
#include "toy2d/collect.h"

namespace assistopt {
namespace {

// 150 games of the default toy collection (the paper's C_dataset^train), made once.
const core::Dataset& ToyData() {
  static const core::Dataset data = toy2d::Collect(toy2d::GameConfig{}, toy2d::CollectionConfig{});
  return data;
}

// experiments/toy2d/paper.yaml's training section.
core::TrainerOptions ToyTraining(uint64_t seed) {
  core::TrainerOptions o;
  o.hidden = 39;
  o.epochs = 300;
  o.patience = 60;
  o.batch_size = 4;
  o.validation_fraction = 0.1;
  o.seed = seed;
  return o;
}

// range(0): models per lockstep group (1 = one model per core, Trainer::Train); 8 models
// (seeds 1-8) on 2 threads, each thread taking groups in turn.
void BM_TrainToyModels(benchmark::State& state) {
  const int group = static_cast<int>(state.range(0));
  constexpr int kModels = 8, kThreads = 2;
  const core::Dataset& data = ToyData();
  long long epochs = 0;
  for (auto _ : state) {
    std::vector<long long> epochs_of(kModels / group, 0);
    core::ParallelFor(kModels / group, kThreads, [&](int g, int) {
      std::vector<core::TrainerOptions> options;
      for (int k = 0; k < group; ++k) options.push_back(ToyTraining(1 + g * group + k));
      if (group == 1) {
        epochs_of[g] = static_cast<long long>(core::Trainer(options[0]).Train(data).history.size());
        return;
      }
      const std::vector<const core::Dataset*> sets(group, &data);
      for (const core::TrainingResult& r : core::TrainInLockstep(options, sets))
        epochs_of[g] += static_cast<long long>(r.history.size());
    });
    for (long long e : epochs_of) epochs += e;
  }
  // Models per second of wall time (x 60: per minute).
  state.counters["models_per_s"] = benchmark::Counter(
      kModels * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["epochs"] =
      static_cast<double>(epochs) / static_cast<double>(std::max<int64_t>(1, state.iterations()));
}
BENCHMARK(BM_TrainToyModels)
    ->ArgName("group")
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Iterations(1)
    ->Repetitions(3)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace assistopt
