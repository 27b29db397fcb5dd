// `assistopt robot prepare`: the paper's washing data and models (section 4.1-4.2), per
// phase: collect uncorrected trials (person off: the baseline, and the labeller's
// calibration) and taught trials (person on) -> calibrate the robust labeller -> label
// p (literal and robust, graded against the simulator's ground truth, also on trials of
// a differently configured person) -> preprocess -> train one model per training seed
// -> p prediction on held-out trials. Plan, compute and report are separate functions.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/trainer.h"
#include "experiments/config_keys.h"
#include "experiments/robot_collect.h"
#include "experiments/robot_dirt_eval.h"
#include "robot/washing/labeller.h"
#include "robot/washing/preprocess.h"

namespace assistopt::experiments {

struct PrepareConfig {
  std::vector<robot::WashPhase> phases{robot::WashPhase::kRinse, robot::WashPhase::kScrub};
  std::string objects = "training";  // paper: the 9 training objects
  int trials = 10;                   // per object (paper: 10)
  unsigned long long first_seed = 1;
  int heldout_trials = 2;       // the last trials of each object: not trained on, p prediction
  SimCollectOptions sim;        // steps, torso, simulator options
  int other_person_trials = 2;  // per object, by the differently configured person
  robot::sim::PersonOptions other_person;  // (set in DefaultOtherPerson())
  robot::washing::LiteralLabellerOptions literal;
  robot::washing::RobustLabellerOptions robust;
  // The scrub labeller's release_steps (-1: robust.release_steps). Why a phase may differ:
  // a rinse hold ends whenever the splash is over, so the step in which the person let go
  // looks released and the run needs its one-step extension; a scrub hold ends when the
  // robot lifts, and the lift's own tracking residual already keeps that step on, so the
  // extension labels one step past every push (measured: 694 of the 730 false positive
  // steps of the 90 taught scrubs, 2026-12-17).
  int scrub_release_steps = -1;
  // The same for the sampled rule: the scrub's sample_rule.pad_before and trim_after (-1: the
  // shared ones). A scrub hold both shows later (the onset ramp pulls against the sponge's
  // contact, which the closed-chain channel partly cancels) and ends in the arm springing
  // back from its deflection when the robot lifts, which outlasts the hand; a rinse hold
  // does neither (chosen on paper.yaml's data: checks/sampled_labeller.yaml).
  int scrub_pad_before = -1;
  int scrub_trim_after = -1;
  robot::washing::EpisodeU episode_u = robot::washing::EpisodeU::kCommand;  // ToEpisode's u
  robot::washing::PreprocessConfig preprocessing;
  core::TrainerOptions training;
  std::vector<unsigned long long> training_seeds{1, 2, 3};
  bool evaluate_dirt = true;  // grade the dirt detector on the head camera (dirt.md)
  DirtEvalOptions dirt;
  bool IsValid(std::string* error) const;
};

// A person unlike the default one: other forces, thresholds and reaction times.
robot::sim::PersonOptions DefaultOtherPerson();

// Strict YAML (unknown keys are errors naming file and key); missing keys keep defaults.
PrepareConfig LoadPrepareConfig(const std::string& path);
nlohmann::json PrepareConfigJson(const PrepareConfig& config);
// The scene keys of a `sim` section that the models' dynamics depend on (torso_lift, grasp,
// sponge_over), as the config writes them: what `robot ablation` compares between the
// prepared data's scene and its own.
nlohmann::json SceneConfigJson(const robot::sim::SimOptions& sim, double torso_lift);
// Every key the YAML may set, with its type, default and role (docs/config_keys.md).
std::vector<ConfigKey> PrepareConfigKeys();
// docs/config/robot_keys.md: the prepare and ablation keys as a Markdown page
// (`assistopt robot keys`).
std::string RobotKeyReference();
// --quick: a few trials on 3 objects, short training (for CI and smoke runs).
void MakeQuick(PrepareConfig* config);

// Runs everything for every phase and writes into `out`:
//   <phase>/uncorrected/, <phase>/taught/, <phase>/other_person/   raw trials
//   <phase>/labeller.json, <phase>/dataset/, <phase>/models/model_seed<k>.model,
//   <phase>/learning_curves.csv, labelling.{md,json}, data.{md,json}, learning_curves.png,
//   dirt.{md,json} and dirt_<object>.png (when evaluate_dirt)
// Returns the summary JSON (also in data.json).
nlohmann::json RunPrepare(const PrepareConfig& config, const std::string& out,
                          const nlohmann::json& run_record);

}  // namespace assistopt::experiments
