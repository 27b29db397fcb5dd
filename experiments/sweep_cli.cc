// `assistopt sweep --config FILE --out DIR`: the reach/avoid trade-off (issue 7).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "core/atomic_file.h"
#include "experiments/cli.h"
#include "experiments/cli_paths.h"
#include "experiments/sweep.h"

namespace assistopt::experiments {
namespace {

struct SweepArgs {
  std::string config = "experiments/toy2d/sweeps/tradeoff.yaml";
  std::string out = "results/toy2d";
  bool quick = false;
  int jobs = 0;
  long long seed = 1;
};

void AddSweepCommands(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sweep = app.add_subcommand(
      "sweep", "evaluate a grid of objective/solver/game/data options on validation seeds, select each method's "
               "best point, report it on test seeds (resumable: finished points are skipped)");
  sweep->add_option("--config", args->config, "sweep YAML")->capture_default_str();
  sweep->add_option("--out", args->out, "output folder (records.jsonl, models/, tradeoff.{md,json,png})")
      ->capture_default_str()->check(OutputFolder());
  sweep->add_flag("--quick", args->quick, "tiny data and training, few episodes, 2 values per axis (smoke run)");
  sweep->add_option("--jobs", args->jobs, "points run at once (default: the file's jobs)");
  sweep->add_option("--seed", args->seed, "recorded with the run")->capture_default_str()->check(SeedValue());
  sweep->callback([args] {
    SweepConfig c = LoadSweepConfig(args->config);
    if (args->quick) MakeQuick(&c);
    if (args->jobs > 0) c.jobs = args->jobs;
    SweepOptions o;
    o.out = args->out;
    o.seed = args->seed;
    const nlohmann::json j = RunSweep(c, o);
    std::cout << core::ReadFile(args->out + "/tradeoff.md");
    std::fprintf(stderr, "sweep: wrote %s/tradeoff.{md,json,png} and records.jsonl in %.0f s\n", args->out.c_str(),
                 j["seconds"].get<double>());
  });
}

const bool kRegistered = RegisterCommands("sweep", &AddSweepCommands);

}  // namespace
}  // namespace assistopt::experiments
