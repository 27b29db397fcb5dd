// `assistopt robot ...`: the simulated PR2 washing scene.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "experiments/cli.h"
#include "experiments/run_record.h"
#include "experiments/robot_collect.h"
#include "experiments/robot_demo.h"
#include "experiments/robot_prepare.h"

namespace assistopt::experiments {
namespace {

void AddRobotCommands(CLI::App& app) {
  CLI::App* robot =
      app.add_subcommand("robot", "the PR2 washing task on the simulated PR2 (paper section 4)");
  robot->require_subcommand(1);
  auto options = std::make_shared<DemoOptions>();
  auto out = std::make_shared<std::string>();
  CLI::App* demo = robot->add_subcommand("demo",
                                         "run the initial trajectory of one phase with the "
                                         "simulated person; write episode, metrics, figures");
  demo->add_option("--phase", options->phase, "rinse or scrub")->required();
  demo->add_option("--object", options->object,
                   "object from the paper's table (e.g. round_plate, test_fork)")
      ->required();
  demo->add_option("--out", *out, "output folder (default results/robot/demo_<phase>_<object>)");
  demo->add_option("--seed", options->seed, "seed (dirt, sway, noise)");
  demo->add_option("--steps", options->steps, "2 Hz steps (0: paper's 80 rinse / 150 scrub)");
  demo->add_option("--torso", options->torso_lift, "torso lift [m]");
  demo->add_flag("!--no-person", options->person, "run without the simulated person");
  demo->callback([options, out] {
    const DemoResult r = RunDemo(*options);
    const std::string dir =
        out->empty() ? "results/robot/demo_" + options->phase + "_" + options->object : *out;
    nlohmann::json config = {{"phase", options->phase},
                             {"object", options->object},
                             {"steps", options->steps},
                             {"person", options->person},
                             {"torso_lift", options->torso_lift}};
    WriteDemo(r, dir,
                              RunRecord(static_cast<long long>(options->seed), config).dump());
    const auto& m = r.metrics;
    std::cout << options->phase << " " << options->object << " seed " << options->seed << ": "
              << r.record.episode.length() << " steps, splash " << m.splash << ", coverage "
              << m.coverage << ", dirt left " << m.dirt_left << ", dish displacement "
              << m.dish_displacement << " m / " << m.dish_rotation << " rad"
              << (m.dropped ? " (dropped)" : "") << ", assistance share " << r.assistance_share
              << " (" << r.events.size() << " pushes), " << r.sim_steps_per_second
              << " sim steps/s, wall " << r.wall_seconds << " s\n"
              << "wrote " << dir << "\n";
  });
  struct CollectArgs {
    std::string phase, objects = "training", out, person = "on";
    int trials = 10;
    int steps = 0;
    unsigned long long first_seed = 1;
  };
  auto c = std::make_shared<CollectArgs>();
  CLI::App* collect = robot->add_subcommand(
      "collect", "collect taught trials (paper 4.1): the initial trajectory with the person "
                 "correcting it, one raw trial record per object and trial; resumable");
  collect->add_option("--phase", c->phase, "rinse or scrub")->required();
  collect->add_option("--objects", c->objects, "training, test, all or NAME[,NAME...]");
  collect->add_option("--trials", c->trials, "trials per object (paper: 10)");
  collect->add_option("--out", c->out, "output folder (one sub-folder per trial)")->required();
  collect->add_option("--first-seed", c->first_seed, "trial k uses seed first_seed + k");
  collect->add_option("--person", c->person, "on (taught) or off (uncorrected; calibration)");
  collect->add_option("--steps", c->steps, "2 Hz steps (0: the paper's 80 rinse / 150 scrub)");
  collect->callback([c] {
    if (c->out.empty()) throw std::invalid_argument("robot collect: --out is empty");
    if (c->person != "on" && c->person != "off")
      throw std::invalid_argument("robot collect: --person '" + c->person + "' is not on or off");
    robot::washing::CollectOptions o;
    o.phase = robot::ParseWashPhase(c->phase);
    o.objects = ResolveObjects(c->objects);
    o.trials = c->trials;
    o.first_seed = c->first_seed;
    o.person = c->person == "on";
    std::string error;
    if (!o.IsValid(&error)) throw std::invalid_argument("robot collect: " + error);
    SimCollectOptions so;
    so.steps = c->steps;
    const robot::washing::CollectSummary s =
        robot::washing::Collect(MakeSimTrialRunner(so), o, c->out, &std::cout);
    std::cout << "collected " << s.trials_run << " trials (" << s.trials_resumed
              << " already done, " << s.trials_dropped << " dropped) in " << s.wall_seconds
              << " s into " << c->out << "\n";
  });
  struct PrepareArgs {
    std::string config, out;
    bool quick = false;
    long long seed = 1;
  };
  auto pa = std::make_shared<PrepareArgs>();
  CLI::App* prepare = robot->add_subcommand(
      "prepare", "the paper's washing data and models: collect (uncorrected and taught), "
                 "label, preprocess, train one model per phase and training seed; reports");
  prepare->add_option("--config", pa->config, "YAML config (experiments/robot/paper.yaml)")
      ->required();
  prepare->add_option("--out", pa->out, "output folder")->required();
  prepare->add_flag("--quick", pa->quick, "a few trials on 3 objects and short training");
  prepare->callback([pa] {
    if (pa->out.empty()) throw std::invalid_argument("robot prepare: --out is empty");
    PrepareConfig c = LoadPrepareConfig(pa->config);
    if (pa->quick) MakeQuick(&c);
    std::string error;
    if (!c.IsValid(&error)) throw std::invalid_argument("robot prepare: " + error);
    std::filesystem::create_directories(pa->out);
    const nlohmann::json run = RunRecord(static_cast<long long>(c.first_seed), PrepareConfigJson(c));
    const nlohmann::json data = RunPrepare(c, pa->out, run);
    std::cout << "wrote " << pa->out << "/{data,labelling}.{md,json} in "
              << data["wall_seconds"].get<double>() << " s\n";
  });
  struct DirtArgs {
    std::string out;
    bool quick = false;
  };
  auto da = std::make_shared<DirtArgs>();
  CLI::App* dirt = robot->add_subcommand(
      "dirt-eval", "grade the dirt detector on the simulated head camera against the "
                   "simulator's dirt (every object; dirty and clean dishes)");
  dirt->add_option("--out", da->out, "output folder (dirt.md, dirt.json, figures)")->required();
  dirt->add_flag("--quick", da->quick, "one dirty and one clean scene per object");
  dirt->callback([da] {
    if (da->out.empty()) throw std::invalid_argument("robot dirt-eval: --out is empty");
    DirtEvalOptions o;
    if (da->quick) o.dirty_scenes_per_object = o.clean_scenes_per_object = 1;
    EvaluateDirtDetection(o, da->out, RunRecord(static_cast<long long>(o.first_seed), {}));
  });
}

const bool kRegistered = RegisterCommands("robot", &AddRobotCommands);

}  // namespace
}  // namespace assistopt::experiments
