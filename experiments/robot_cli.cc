// `assistopt robot ...`: the simulated PR2 washing scene.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "experiments/cli.h"
#include "experiments/cli_paths.h"
#include "experiments/robot_ablation.h"
#include "experiments/robot_collect.h"
#include "experiments/robot_demo.h"
#include "experiments/robot_p_floor.h"
#include "experiments/robot_prepare.h"
#include "experiments/robot_summary.h"
#include "experiments/robot_wash.h"
#include "experiments/run_record.h"
#include "robot/sim/dishes.h"
#include "robot/washing/figures.h"

namespace assistopt::experiments {
namespace {

// `robot demo`: one rinse or scrub episode of the initial trajectory with the person.
void AddDemoCommand(CLI::App* robot) {
  auto options = std::make_shared<DemoOptions>();
  auto out = std::make_shared<std::string>();
  CLI::App* demo = robot->add_subcommand("demo",
                                         "run the initial trajectory of one phase with the "
                                         "simulated person; write episode, metrics, figures");
  auto demo_phase = std::make_shared<std::string>();
  demo->add_option("--phase", *demo_phase, "rinse or scrub")->required();
  demo->add_option("--object", options->object,
                   "object from the paper's table (e.g. round_plate, test_fork)")
      ->required();
  demo->add_option("--out", *out, "output folder (default results/robot/demo_<phase>_<object>)")
      ->check(OutputFolder());
  demo->add_option("--seed", options->seed, "seed (dirt, sway, noise)")->check(SeedValue());
  demo->add_option("--steps", options->steps, "2 Hz steps (0: paper's 80 rinse / 150 scrub)");
  demo->add_option("--torso", options->torso_lift, "torso lift [m]");
  demo->add_flag("!--no-person", options->person, "run without the simulated person");
  demo->callback([options, out, demo_phase] {
    options->phase = robot::ParseWashPhase(*demo_phase);
    const DemoResult r = RunDemo(*options);
    const std::string dir =
        out->empty() ? "results/robot/demo_" + *demo_phase + "_" + options->object : *out;
    nlohmann::json config = {{"phase", *demo_phase},
                             {"object", options->object},
                             {"steps", options->steps},
                             {"person", options->person},
                             {"torso_lift", options->torso_lift}};
    WriteDemo(r, dir, RunRecord(static_cast<long long>(options->seed), config).dump());
    const auto& m = r.metrics;
    std::cout << *demo_phase << " " << options->object << " seed " << options->seed << ": "
              << r.record.episode.length() << " steps, splash " << m.splash << ", coverage "
              << m.coverage << ", dirt left " << m.dirt_left << ", dish displacement "
              << m.dish_displacement << " m / " << m.dish_rotation << " rad"
              << (m.dropped ? " (dropped)" : "") << ", assistance share " << r.assistance_share
              << " (" << r.events.size() << " pushes), " << r.sim_steps_per_second
              << " sim steps/s, wall " << r.wall_seconds << " s\n"
              << "wrote " << dir << "\n";
  });
}

// `robot collect`: taught trials (paper 4.1).
void AddCollectCommand(CLI::App* robot) {
  struct CollectArgs {
    std::string phase, objects = "training", out, person = "on", config;
    int trials = 10;
    int steps = 0;
    unsigned long long first_seed = 1;
  };
  auto c = std::make_shared<CollectArgs>();
  CLI::App* collect = robot->add_subcommand(
      "collect",
      "collect taught trials (paper 4.1): the initial trajectory with the person "
      "correcting it, one raw trial record per object and trial; resumable");
  collect->add_option("--phase", c->phase, "rinse or scrub")->required();
  collect->add_option("--objects", c->objects, "training, test, all or NAME[,NAME...]");
  collect->add_option("--trials", c->trials, "trials per object (paper: 10)");
  collect->add_option("--out", c->out, "output folder (one sub-folder per trial)")
      ->required()
      ->check(OutputFolder());
  collect->add_option("--first-seed", c->first_seed, "trial k uses seed first_seed + k")
      ->check(SeedValue());
  collect->add_option("--person", c->person, "on (taught) or off (uncorrected; calibration)");
  CLI::Option* steps =
      collect->add_option("--steps", c->steps, "2 Hz steps (0: the paper's 80 rinse / 150 scrub)");
  collect
      ->add_option("--config", c->config,
                   "a `robot prepare` YAML whose `sim` section sets the scene (torso, steps, "
                   "scene seed offset, grasp, sponge rule, the person, effort samples per "
                   "step); --steps overrides")
      ->check(CLI::ExistingFile);
  collect->callback([c, steps] {
    if (c->person != "on" && c->person != "off")
      throw std::invalid_argument("robot collect: --person '" + c->person + "' is not on or off");
    robot::washing::CollectOptions o;
    o.phase = robot::ParseWashPhase(c->phase);
    o.objects = ResolveObjects(c->objects);
    o.trials = c->trials;
    o.first_seed = c->first_seed;
    o.person = c->person == "on";
    SimCollectOptions so;
    if (!c->config.empty()) so = LoadPrepareConfig(c->config).sim;
    if (c->config.empty() || steps->count() > 0) so.steps = c->steps;
    o.effort_samples = so.effort_samples;
    std::string error;
    if (!o.IsValid(&error)) throw std::invalid_argument("robot collect: " + error);
    const robot::washing::CollectSummary s =
        robot::washing::Collect(MakeSimTrialRunner(so), o, c->out, &std::cout);
    std::cout << "collected " << s.trials_run << " trials (" << s.trials_resumed
              << " already done, " << s.trials_dropped << " dropped) in " << s.wall_seconds
              << " s into " << c->out << "\n";
  });
}

// `robot prepare`, `robot ablation` and `robot reproduce` (both in a row): they share the loaders.
void AddPrepareAndAblationCommands(CLI::App* robot) {
  struct PrepareArgs {
    std::string config, out;
    bool quick = false;
    long long seed = 1;
  };
  auto pa = std::make_shared<PrepareArgs>();
  CLI::App* prepare = robot->add_subcommand(
      "prepare",
      "the paper's washing data and models: collect (uncorrected and taught), "
      "label, preprocess, train one model per phase and training seed; reports");
  prepare->add_option("--config", pa->config, "YAML config (experiments/robot/paper.yaml)")
      ->required();
  prepare->add_option("--out", pa->out, "output folder")->required()->check(OutputFolder());
  prepare->add_flag("--quick", pa->quick, "a few trials on 3 objects and short training");
  // Shared by `prepare` and `reproduce`: load, --quick, validate, run; returns data.json.
  auto run_prepare = [](const char* command, const std::string& config, bool quick,
                        const std::string& out) {
    PrepareConfig c = LoadPrepareConfig(config);
    if (quick) MakeQuick(&c);
    std::string error;
    if (!c.IsValid(&error)) throw std::invalid_argument(std::string(command) + ": " + error);
    std::filesystem::create_directories(out);
    return RunPrepare(c, out,
                      RunRecord(static_cast<long long>(c.first_seed), PrepareConfigJson(c)));
  };
  prepare->callback([pa, run_prepare] {
    const nlohmann::json data = run_prepare("robot prepare", pa->config, pa->quick, pa->out);
    std::cout << "wrote " << pa->out << "/{data,labelling}.{md,json} in "
              << data["wall_seconds"].get<double>() << " s\n";
  });
  struct AblationArgs {
    std::string config, prepared, out;
    bool quick = false;
    int threads = 0;
  };
  auto aa = std::make_shared<AblationArgs>();
  auto run_ablation = [](const AblationArgs& a, const std::string& prepared,
                         const std::string& out) {
    // The whole file must be a valid robot config, as for wash, collect and reproduce: a
    // broken prepare section (sim.person.stiffness: bogus) passed here alone (hostile input).
    LoadPrepareConfig(a.config);
    AblationConfig c = LoadAblationConfig(a.config);
    if (a.quick) MakeQuickAblation(&c);
    if (a.threads > 0) c.threads = a.threads;
    std::string error;
    if (!c.IsValid(&error)) throw std::invalid_argument("robot ablation: " + error);
    const nlohmann::json run =
        RunRecord(static_cast<long long>(c.first_seed), AblationConfigJson(c));
    const nlohmann::json j = RunAblation(c, prepared, out, run, &std::cout);
    std::cout << "wrote " << out << "/washing.{md,json} (" << j["episodes"].get<size_t>()
              << " episodes, " << j["resumed"].get<int>() << " resumed) in "
              << j["wall_seconds"].get<double>() << " s\n";
  };
  CLI::App* ablation = robot->add_subcommand(
      "ablation",
      "the washing ablation (paper 4.3): No BP, BP without p / u / s, full BP and "
      "more solvers on the test dishes with the prepared models; resumable");
  ablation->add_option("--config", aa->config, "YAML config (its washing: section)")->required();
  ablation->add_option("--prepared", aa->prepared, "folder `robot prepare` wrote (its models)")
      ->required()
      ->check(CLI::ExistingDirectory);  // a file was read as a folder without data.json
  ablation->add_option("--out", aa->out, "output folder (washing.{md,json}, episodes/, traces/)")
      ->required()
      ->check(OutputFolder());
  ablation->add_flag("--quick", aa->quick, "2 objects, 1 seed, No BP and full BP, short phases");
  ablation->add_option("--threads", aa->threads, "episodes run in parallel (0: the config's)")
      ->check(CLI::Range(0, 256));  // -1 meant "the config's" without a word
  ablation->callback([aa, run_ablation] {
    if (aa->prepared.empty()) throw std::invalid_argument("robot ablation: --prepared is empty");
    run_ablation(*aa, aa->prepared, aa->out);
  });
  auto ra = std::make_shared<AblationArgs>();
  CLI::App* reproduce = robot->add_subcommand(
      "reproduce",
      "the paper's washing half end to end: `robot prepare` (data, labels, models) "
      "into OUT, then `robot ablation` into OUT/washing");
  reproduce->add_option("--config", ra->config, "YAML config (experiments/robot/paper.yaml)")
      ->required();
  reproduce->add_option("--out", ra->out, "output folder")->required()->check(OutputFolder());
  reproduce->add_flag("--quick", ra->quick, "a few trials, short training, a small ablation");
  reproduce->add_option("--threads", ra->threads, "ablation episodes in parallel (0: config)")
      ->check(CLI::Range(0, 256));  // -1 meant "the config's" without a word
  reproduce->callback([ra, run_prepare, run_ablation] {
    LoadAblationConfig(ra->config);  // a bad washing: section fails before the long prepare
    const nlohmann::json data = run_prepare("robot reproduce", ra->config, ra->quick, ra->out);
    std::cout << "prepared " << ra->out << " in " << data["wall_seconds"].get<double>() << " s\n";
    run_ablation(*ra, ra->out, ra->out + "/washing");
  });
}

// `robot wash`: one episode by back-propagation through a trained model.
void AddWashCommand(CLI::App* robot) {
  struct WashArgs {
    // solver empty: the config's washing.solver with its options (nsgd without a config).
    std::string phase, object = "test_fork", condition = "full_bp", solver, model, out, config;
    unsigned long long seed = 5001;
    int steps = 0;
    bool person = true;
    double abort_threshold = -1;  // < 0: the config's (paper 0.8)
    int max_retries = -1;         // < 0: the config's
  };
  auto wa = std::make_shared<WashArgs>();
  CLI::App* wash = robot->add_subcommand(
      "wash",
      "one washing episode by back-propagation through a trained model on the "
      "simulated PR2 (the person watching); writes episode.json, trace.csv, frames");
  wash->add_option("--phase", wa->phase, "rinse or scrub")->required();
  wash->add_option("--model", wa->model, "model file (robot prepare: <phase>/models/*.model)")
      ->required();
  wash->add_option("--object", wa->object, "object from the paper's table");
  wash->add_option("--condition", wa->condition,
                   "no_bp, bp_without_p, bp_without_u, bp_without_s, full_bp");
  wash->add_option("--solver", wa->solver,
                   "registered solver (assistopt solvers list), with its default options; "
                   "default: the config's washing.solver, or nsgd");
  wash->add_option("--seed", wa->seed, "scene seed")->check(SeedValue());
  wash->add_option("--steps", wa->steps, "2 Hz steps (0: the paper's 80 rinse / 150 scrub)")
      ->check(CLI::Range(0, 100000));
  wash->add_flag("!--no-person", wa->person, "nobody watches (no ground truth of help)");
  wash->add_option("--config", wa->config, "YAML config whose washing: section sets the options");
  wash->add_option("--abort-threshold", wa->abort_threshold,
                   "abort when p_pred >= this, in (0, 1] (default: the config's, paper 0.8)")
      ->check(NumberIn(0.0, 1.0, /*lower_open=*/true));
  wash->add_option("--max-retries", wa->max_retries, "retries after aborts (default: the config's)")
      ->check(CLI::Range(0, 100));
  wash->add_option("--out", wa->out, "output folder")->required()->check(OutputFolder());
  wash->callback([wa] {
    WashEpisodeSpec spec;
    spec.phase = robot::ParseWashPhase(wa->phase);
    robot::sim::FindDish(wa->object);
    spec.object = wa->object;
    spec.seed = wa->seed;
    spec.condition = robot::washing::ParseCondition(wa->condition);
    // The whole file must be a robot config (its washing: section is what is used): another
    // command's config (toy2d's game:, collection:, ...) is an error, not the defaults.
    if (!wa->config.empty()) LoadPrepareConfig(wa->config);
    const AblationConfig config =
        wa->config.empty() ? AblationConfig{} : LoadAblationConfig(wa->config);
    SimWashOptions o = config.wash;
    // The config's solver row was validated and then replaced by nsgd without a word
    // (hostile input, 2026-12-24); --solver now replaces it only when given.
    spec.solver = config.solver;
    if (!wa->solver.empty()) spec.solver = SolverSpec{.name = wa->solver};
    o.person = wa->person;
    if (wa->abort_threshold >= 0) o.controller.abort_threshold = wa->abort_threshold;
    if (wa->max_retries >= 0) o.controller.max_retries = wa->max_retries;
    if (wa->steps > 0) o.controller.rinse_steps = o.controller.scrub_steps = wa->steps;
    const core::AutoregressiveModel model = core::LoadModel(wa->model, core::Layout::Washing());
    RequireModelOfPhase(model, spec.phase, wa->model);
    const int n = spec.phase == robot::WashPhase::kRinse ? o.controller.rinse_steps
                                                         : o.controller.scrub_steps;
    std::vector<int> frames;
    for (int f = 0; f < 5; ++f) frames.push_back(f * (n - 1) / 4);
    // Before the episode: an --out that cannot be made fails now, not after the simulation.
    std::filesystem::create_directories(wa->out);
    const WashEpisodeResult r = RunSimWashEpisode(model, spec, o, frames);
    nlohmann::json j = WashEpisodeJson(r);
    j["run"] = RunRecord(static_cast<long long>(wa->seed), {{"model", wa->model}});
    core::WriteFileAtomically(wa->out + "/episode.json", j.dump(1));
    core::WriteFileAtomically(wa->out + "/trace.csv", WashTraceCsv(r));
    if (!r.frames.empty())
      robot::washing::WriteFramesPng(r.frames, r.frame_steps, wa->out + "/frames.png");
    std::cout << spec.Key() << ": " << (r.success ? "success" : "failed: " + r.failure)
              << ", person's share " << r.metrics.at("assistance_share") << ", mean p_pred "
              << r.metrics.at("mean_p_pred") << ", aborts " << r.metrics.at("aborts") << ", wall "
              << r.metrics.at("wall_seconds") << " s; wrote " << wa->out << "\n";
  });
}

// `robot dirt-eval`: the dirt detector graded against the simulator.
void AddDirtEvalCommand(CLI::App* robot) {
  struct DirtArgs {
    std::string out;
    bool quick = false;
  };
  auto da = std::make_shared<DirtArgs>();
  CLI::App* dirt =
      robot->add_subcommand("dirt-eval",
                            "grade the dirt detector on the simulated head camera against the "
                            "simulator's dirt (every object; dirty and clean dishes)");
  dirt->add_option("--out", da->out, "output folder (dirt.md, dirt.json, figures)")
      ->required()
      ->check(OutputFolder());
  dirt->add_flag("--quick", da->quick, "one dirty and one clean scene per object");
  dirt->callback([da] {
    DirtEvalOptions o;
    if (da->quick) o.dirty_scenes_per_object = o.clean_scenes_per_object = 1;
    EvaluateDirtDetection(o, da->out, RunRecord(static_cast<long long>(o.first_seed), {}));
  });
}

// `robot p-floor`: whether any control could have kept the model under the abort level.
void AddPFloorCommand(CLI::App* robot) {
  struct PFloorArgs {
    PFloorOptions options;
    std::string out;
  };
  auto pa = std::make_shared<PFloorArgs>();
  CLI::App* c = robot->add_subcommand(
      "p-floor",
      "replay traced washing episodes through their models and minimise p_pred over u at "
      "every step (the step's reach and the whole joint range): could a control have avoided "
      "the abort?");
  c->add_option("--prepared", pa->options.prepared, "the prepare folder the models came from")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--traces", pa->options.traces, "a folder of trace CSVs (robot ablation's traces/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--condition", pa->options.condition, "traces of this condition (\"\" = all)")
      ->capture_default_str();
  c->add_option("--threshold", pa->options.threshold, "the abort level")
      ->capture_default_str()
      ->check(NumberIn(0.0, 1.0));
  c->add_option("--max-traces", pa->options.max_traces, "at most this many traces (0 = all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--out", pa->out, "output prefix (PREFIX.md, PREFIX.json)")
      ->required()
      ->check(OutputPrefix());
  c->callback([pa] { PFloor(pa->options, pa->out); });
}

// `robot summary`: several ablations' washing.json side by side against their No BP rows.
void AddSummaryCommand(CLI::App* robot) {
  auto folders = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* c = robot->add_subcommand(
      "summary",
      "several washing ablations side by side (washing.json of each): every row against its "
      "run's No BP row on the goal of needing the person half as often");
  c->add_option("--results", *folders, "ablation folders (each with washing.json), in row order")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--out", *out, "Markdown file to write (also printed)")->check(OutputFile());
  c->callback([folders, out] {
    if (!out->empty()) {
      std::vector<std::string> inputs;
      for (const std::string& f : *folders) inputs.push_back(f + "/washing.json");
      RefuseOutputAmongInputs(*out, inputs, "robot summary");
    }
    const auto runs = ReadResultsOfFolders(*folders, "washing.json");
    const std::string table = AblationSummaryTable(runs);
    if (!out->empty()) core::WriteFileAtomically(*out, table);
    std::cout << table;
  });
}

void AddRobotCommands(CLI::App& app) {
  CLI::App* robot =
      app.add_subcommand("robot", "the PR2 washing task on the simulated PR2 (paper section 4)");
  robot->require_subcommand(1);
  robot->add_subcommand("keys", "print every config key with its type, default and role (Markdown)")
      ->callback([] { std::cout << RobotKeyReference(); });
  AddDemoCommand(robot);
  AddCollectCommand(robot);
  AddPrepareAndAblationCommands(robot);
  AddWashCommand(robot);
  AddDirtEvalCommand(robot);
  AddPFloorCommand(robot);
  AddSummaryCommand(robot);
}

const bool kRegistered = RegisterCommands("robot", &AddRobotCommands);

}  // namespace
}  // namespace assistopt::experiments
