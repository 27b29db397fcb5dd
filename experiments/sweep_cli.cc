// `assistopt sweep --config FILE --out DIR`: the reach/avoid trade-off (issue 7).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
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
  std::string shard;       // "K/N"
  std::string emit_slurm;  // script path
  int shards = 4;
  std::vector<std::string> merge_dirs;
};

SweepConfig Load(const SweepArgs& a) {
  SweepConfig c = LoadSweepConfig(a.config);
  if (a.quick) MakeQuick(&c);
  if (a.jobs > 0) c.jobs = a.jobs;
  return c;
}

void PrintReport(const SweepArgs& a, const nlohmann::json& j) {
  std::cout << core::ReadFile(a.out + "/tradeoff.md");
  std::fprintf(stderr, "sweep: wrote %s/tradeoff.{md,json,png} and records.jsonl in %.0f s\n",
               a.out.c_str(), j["seconds"].get<double>());
}

void AddSweepCommands(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "evaluate a grid of objective/solver/game/data options on validation seeds, select each "
      "method's "
      "best point, report it on test seeds (resumable: finished points are skipped)");
  sweep->add_option("--config", args->config, "sweep YAML")->capture_default_str();
  sweep
      ->add_option("--out", args->out,
                   "output folder (records.jsonl, models/, tradeoff.{md,json,png})")
      ->capture_default_str()
      ->check(OutputFolder());
  sweep->add_flag("--quick", args->quick,
                  "tiny data and training, few episodes, 2 values per axis (smoke run)");
  sweep->add_option("--jobs", args->jobs, "points run at once (default: the file's jobs)")
      ->check(CLI::Range(0, 256));  // -1 meant the default without a word
  sweep->add_option("--seed", args->seed, "recorded with the run")
      ->capture_default_str()
      ->check(SeedValue());
  sweep->add_option("--shard", args->shard,
                    "K/N: run shard K of N (its models, then its validation points, into "
                    "OUT/records.shard-K-of-N.jsonl); then `sweep merge`");
  sweep->add_option(
      "--emit-slurm", args->emit_slurm,
      "write a bash script that submits --shards shards as a SLURM job array plus the merge job");
  sweep->add_option("--shards", args->shards, "shards of --emit-slurm")->capture_default_str();

  CLI::App* merge = sweep->add_subcommand("merge",
                                          "after the shards: merge their records (refusing another "
                                          "plan's), run the test evaluations and "
                                          "write the tables, JSON and figures");
  merge->add_option("--config", args->config, "sweep YAML (the shards')")->capture_default_str();
  merge->add_option("--out", args->out, "output folder (the shards' shared folder)")
      ->capture_default_str()
      ->check(OutputFolder());
  merge->add_flag("--quick", args->quick, "the shards ran with --quick");
  merge->add_option("--jobs", args->jobs, "evaluations run at once")
      ->check(CLI::Range(0, 256));  // -1 meant the default without a word
  merge->add_option("dirs", args->merge_dirs,
                    "more folders with shard records and models (no shared folder)");
  merge->callback([args] {
    SweepOptions o;
    o.out = args->out;
    o.seed = args->seed;
    PrintReport(*args, MergeSweep(Load(*args), o, args->merge_dirs));
  });

  sweep->callback([args, merge] {
    if (merge->parsed()) return;  // the subcommand did the work
    const SweepConfig c = Load(*args);
    if (!args->emit_slurm.empty()) {
      if (!args->shard.empty())
        throw std::invalid_argument("sweep: --emit-slurm and --shard exclude each other");
      const std::string binary = std::filesystem::read_symlink("/proc/self/exe").string();
      core::WriteFileAtomically(
          args->emit_slurm,
          SlurmScript(binary, std::filesystem::absolute(args->config).string(),
                      std::filesystem::absolute(args->out).string(), args->shards, c.jobs,
                      args->quick, std::filesystem::current_path().string()));
      std::fprintf(stderr, "sweep: wrote %s (submit with: bash %s)\n", args->emit_slurm.c_str(),
                   args->emit_slurm.c_str());
      return;
    }
    SweepOptions o;
    o.out = args->out;
    o.seed = args->seed;
    if (!args->shard.empty()) o.shard = ParseShard(args->shard);
    const nlohmann::json j = RunSweep(c, o);
    if (!o.shard.whole()) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    PrintReport(*args, j);
  });
}

const bool kRegistered = RegisterCommands("sweep", &AddSweepCommands);

}  // namespace
}  // namespace assistopt::experiments
