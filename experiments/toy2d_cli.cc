// `assistopt toy2d ...`: the path-planning experiment (paper section 3).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/model.h"
#include "experiments/cli.h"
#include "experiments/cli_paths.h"
#include "experiments/run_record.h"
#include "experiments/toy2d_experiment.h"
#include "experiments/train_model.h"

namespace assistopt::experiments {
namespace {

struct Toy2dArgs {
  std::string config = "experiments/toy2d/paper.yaml";
  std::string out = "results/toy2d";
  std::string data;
  std::string model;
  std::string condition = "bp_up";
  bool quick = false;
  long long seed = 1;
};

Toy2dExperimentConfig LoadWithArgs(const Toy2dArgs& a) {
  // No silent fallback to the struct defaults when the default config is not found (run
  // from another folder, issue 12 item 8): they differ from paper.yaml (epochs 200 vs 300).
  if (!std::filesystem::exists(a.config)) {
    throw std::runtime_error(
        a.config + ": cannot open the config file" +
        (a.config == "experiments/toy2d/paper.yaml"
             ? std::string(" (the default is relative to the repository root: run from there or "
                           "pass --config)")
             : std::string()));
  }
  Toy2dExperimentConfig c = LoadToy2dConfig(a.config);
  if (a.quick) MakeQuick(&c);
  // The seed picks the training seeds (as many as the config lists); collection
  // and evaluation seeds stay those of the config, so evaluation stays held out.
  for (size_t i = 0; i < c.training_seeds.size(); ++i)
    c.training_seeds[i] = a.seed + static_cast<long long>(i);
  return c;
}

void AddToy2dCommands(CLI::App& app) {
  auto args = std::make_shared<Toy2dArgs>();
  CLI::App* toy = app.add_subcommand("toy2d", "the Box2D path-planning game (paper section 3)");
  toy->require_subcommand(1);

  CLI::App* reproduce =
      toy->add_subcommand("reproduce", "collect, train, evaluate; write the path-planning table");
  reproduce->add_option("--config", args->config, "YAML config")->capture_default_str();
  reproduce->add_option("--out", args->out, "output folder")
      ->capture_default_str()
      ->check(OutputFolder());
  reproduce->add_flag("--quick", args->quick, "a small smoke run (CI)");
  reproduce->add_option("--seed", args->seed, "first training seed")
      ->capture_default_str()
      ->check(SeedValue());
  reproduce->callback([args] {
    const Toy2dExperimentConfig c = LoadWithArgs(*args);
    const nlohmann::json j = Reproduce(c, args->out, args->seed, args->config);
    std::cout << core::ReadFile(args->out + "/path_planning.md");
    std::fprintf(stderr, "toy2d: wrote %s/path_planning.{md,json} and figures in %.0f s\n",
                 args->out.c_str(), j["seconds"].get<double>());
  });

  CLI::App* collect = toy->add_subcommand(
      "collect", "play games with the scripted human; save the successful ones");
  collect->add_option("--config", args->config, "YAML config")->capture_default_str();
  collect->add_option("--out", args->out, "dataset folder")->required()->check(OutputFolder());
  collect->add_flag("--quick", args->quick, "a small run");
  collect->callback([args] {
    const Toy2dExperimentConfig c = LoadWithArgs(*args);
    toy2d::CollectionReport report;
    const core::Dataset data = toy2d::Collect(c.game, c.collection, &report);
    core::SaveDataset(data, args->out);
    std::printf("collected %d successful games of %d played (%d touched, %d timed out) into %s\n",
                report.kept, report.attempts, report.discarded_touch, report.discarded_timeout,
                args->out.c_str());
  });

  CLI::App* train =
      toy->add_subcommand("train", "train the autoregressive model on a dataset folder");
  train->add_option("--config", args->config, "YAML config")->capture_default_str();
  train->add_option("--data", args->data, "dataset folder")->required();
  train->add_option("--out", args->out, "model file")->required()->check(OutputFile());
  train->add_flag("--quick", args->quick, "a short training");
  train->add_option("--seed", args->seed, "training seed")
      ->capture_default_str()
      ->check(SeedValue());
  train->callback([args] {
    RefuseOutputAmongInputs(args->out, {args->data, args->config}, "toy2d train");
    Toy2dExperimentConfig c = LoadWithArgs(*args);
    core::TrainerOptions options = c.TrainingFor(args->seed);
    if (options.progress_every == 0) options.progress_every = std::max(1, options.epochs / 20);
    const core::TrainingResult r =
        TrainAndSaveModel(LoadToy2dDataset(args->data), options, {}, args->out);
    std::printf("trained %zu epochs (best %d, validation loss %.5f) -> %s\n", r.history.size(),
                r.best_epoch, r.best_validation_loss, args->out.c_str());
  });

  auto folders = std::make_shared<std::vector<std::string>>();
  auto summary_out = std::make_shared<std::string>();
  CLI::App* summary = toy->add_subcommand(
      "summary", "one table of several reproductions side by side (path_planning.json of each)");
  summary->add_option("--results", *folders, "result folders, in row order")
      ->required()
      ->check(CLI::ExistingDirectory);
  summary->add_option("--out", *summary_out, "Markdown file to write (also printed)")
      ->check(OutputFile());
  summary->callback([folders, summary_out] {
    if (!summary_out->empty()) {
      std::vector<std::string> inputs;
      for (const std::string& f : *folders) inputs.push_back(f + "/path_planning.json");
      RefuseOutputAmongInputs(*summary_out, inputs, "toy2d summary");
    }
    const auto runs = ReadResultsOfFolders(*folders, "path_planning.json");
    const std::string table = SummaryTable(runs);
    if (!summary_out->empty()) core::WriteFileAtomically(*summary_out, table);
    std::cout << table;
  });

  toy->add_subcommand("keys", "print every config key with its type, default and role (Markdown)")
      ->callback([] { std::cout << Toy2dKeyReference(); });

  CLI::App* evaluate = toy->add_subcommand("evaluate", "evaluate a model file under one condition");
  evaluate->add_option("--config", args->config, "YAML config")->capture_default_str();
  evaluate->add_option("--model", args->model, "model file")->required();
  evaluate->add_option("--condition", args->condition, "no_bp | bp_u | bp_p | bp_up")
      ->capture_default_str();
  evaluate->add_flag("--quick", args->quick, "few episodes");
  evaluate->callback([args] {
    const Toy2dExperimentConfig c = LoadWithArgs(*args);
    const core::AutoregressiveModel model = core::LoadModel(args->model, core::Layout::Toy2d());
    const Condition cond = c.PaperCondition(args->condition);
    const ConditionResult r = Evaluate(model, c, cond, c.episodes);
    std::printf("%s: %s\n", cond.name.c_str(), r.metrics.Describe().c_str());
  });
}

const bool kRegistered = RegisterCommands("toy2d", &AddToy2dCommands);

}  // namespace
}  // namespace assistopt::experiments
