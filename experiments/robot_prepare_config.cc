// PrepareConfig <-> YAML / JSON from one declaration per field (BindPrepare): the reader
// and the writer visit the same list, so a field cannot be read and not written (which
// would let a cached result pass for another config).
#include <nlohmann/json.hpp>
#include <type_traits>
#include <utility>
#include <vector>

#include "experiments/config_binding.h"
#include "experiments/robot_ablation.h"
#include "experiments/robot_prepare.h"

namespace assistopt::experiments {

// The config spelling of each enum value (reading, writing and the key reference).
template <>
std::vector<std::pair<robot::washing::PFeedback, const char*>>
EnumSpelling<robot::washing::PFeedback>::Table() {
  return {{robot::washing::PFeedback::kPredicted, "predicted"},
          {robot::washing::PFeedback::kZero, "zero"}};
}
template <>
std::vector<std::pair<robot::washing::CommitU, const char*>>
EnumSpelling<robot::washing::CommitU>::Table() {
  return {{robot::washing::CommitU::kSent, "sent"},
          {robot::washing::CommitU::kMeasured, "measured"}};
}
template <>
std::vector<std::pair<robot::washing::EpisodeU, const char*>>
EnumSpelling<robot::washing::EpisodeU>::Table() {
  return {{robot::washing::EpisodeU::kCommand, "command"},
          {robot::washing::EpisodeU::kMeasured, "measured"}};
}
template <>
std::vector<std::pair<robot::washing::LiveP, const char*>>
EnumSpelling<robot::washing::LiveP>::Table() {
  return {{robot::washing::LiveP::kRow, "row"}, {robot::washing::LiveP::kZero, "zero"}};
}
template <>
std::vector<std::pair<robot::washing::ChangeNorm, const char*>>
EnumSpelling<robot::washing::ChangeNorm>::Table() {
  return {{robot::washing::ChangeNorm::kL2, "l2"},
          {robot::washing::ChangeNorm::kMaxScaled, "max_scaled"}};
}
template <>
std::vector<std::pair<robot::sim::GraspIntegration, const char*>>
EnumSpelling<robot::sim::GraspIntegration>::Table() {
  return {{robot::sim::GraspIntegration::kExplicit, "explicit"},
          {robot::sim::GraspIntegration::kImplicit, "implicit"}};
}
template <>
std::vector<std::pair<robot::sim::SpongeOver, const char*>>
EnumSpelling<robot::sim::SpongeOver>::Table() {
  return {{robot::sim::SpongeOver::kCenter, "center"},
          {robot::sim::SpongeOver::kFootprint, "footprint"}};
}
template <>
std::vector<std::pair<robot::WashPhase, const char*>> EnumSpelling<robot::WashPhase>::Table() {
  std::vector<std::pair<robot::WashPhase, const char*>> t;
  for (robot::WashPhase p : {robot::WashPhase::kRinse, robot::WashPhase::kScrub})
    t.emplace_back(p, robot::ToString(p));
  return t;
}
template <>
std::vector<std::pair<robot::washing::Condition, const char*>>
EnumSpelling<robot::washing::Condition>::Table() {
  using robot::washing::Condition;
  std::vector<std::pair<Condition, const char*>> t;
  for (Condition c : {Condition::kNoBp, Condition::kBpWithoutP, Condition::kBpWithoutU,
                      Condition::kBpWithoutS, Condition::kFullBp})
    t.emplace_back(c, robot::washing::ToString(c));
  return t;
}

namespace {

using robot::WashPhase;
using robot::washing::Condition;

template <typename V>
void BindSolver(V& v, SolverSpec& s) {
  v("name", s.name);
  v("options", s.options);
  v("p_constraint", s.p_constraint);
  v("p_max", s.p_max);
  v("horizon", s.horizon);
  v("anchor_radius", s.anchor_radius);
}

template <typename V>
void BindTrainer(V& v, core::TrainerOptions& t, std::vector<unsigned long long>& seeds) {
  BindTrainerOptions(v, t);
  v("seeds", seeds);
}

template <typename V>
void BindPreprocess(V& v, robot::washing::PreprocessConfig& p) {
  v("smoothing_window", p.smoothing_window);
  v("filter_by_p", p.filter_by_p);
  v("live_p", p.live_p);
  v("augment_copies", p.augment_copies);
  v("augment_u_std", p.augment_u_std);
  v("augment_seed", p.augment_seed);
  v("keep_original", p.keep_original);
}

// The grasp model (robot/sim/sim_pr2.h GraspOptions). The washing section has its own
// copy: an ablation must wash in the scene its models were taught in.
template <typename V>
void BindGrasp(V& v, robot::sim::GraspOptions& g) {
  v("integration", g.integration);
  v("min_stiffness", g.min_stiffness);
  v("min_rot_stiffness", g.min_rot_stiffness);
}

template <typename V>
void BindPerson(V& v, robot::sim::PersonOptions& p) {
  // The hold (how hard and how stiffly the person guides; push_force is only the
  // scripted test pushes'), its timing, and the rules' thresholds and reaction times.
  v("max_force", p.max_force);
  v("stiffness", p.stiffness);
  v("damping", p.damping);
  v("onset", p.onset);
  v("release", p.release);
  v("min_hold", p.min_hold);
  v("push_force", p.push_force);
  v("cooldown", p.cooldown);
  v("splash_threshold", p.splash_threshold);
  v("splash_resolved", p.splash_resolved);
  v("unrinsed_after", p.unrinsed_after);
  v("force_target", p.force_target);
  v("too_hard_time", p.too_hard_time);
  v("too_light_time", p.too_light_time);
  v("press_settle", p.press_settle);
  v("wary", p.wary);
}

template <typename V>
void BindPrepare(V& v, PrepareConfig& c) {
  v("phases", c.phases);
  v("objects", c.objects);
  v("trials", c.trials);
  v("first_seed", c.first_seed);
  v("heldout_trials", c.heldout_trials);
  v("other_person_trials", c.other_person_trials);
  v("episode_u", c.episode_u);
  v.Child("sim", [&](auto& s) {
    s("torso_lift", c.sim.torso_lift);
    s("steps", c.sim.steps);
    s("scene_seed_offset", c.sim.scene_seed_offset);
    s("explore_std", c.sim.explore_std);  // collection only: noise on the commands
    s("explore_correlation", c.sim.explore_correlation);
    s("effort_samples", c.sim.effort_samples);  // efforts per step kept from the stream
    s.Child("grasp", [&](auto& g) { BindGrasp(g, c.sim.sim.grasp); });
    s("sponge_over", c.sim.sim.sponge_over);
    s.Child("person", [&](auto& g) { BindPerson(g, c.sim.sim.person); });  // the teacher
  });
  v.Child("labeller", [&](auto& l) {
    l.Child("literal", [&](auto& s) {
      s("norm", c.literal.norm);
      s("threshold", c.literal.threshold);
    });
    l.Child("robust", [&](auto& s) {
      robot::washing::RobustLabellerOptions& r = c.robust;
      s("gravity", r.features.gravity);
      s("friction", r.features.friction);
      s("command_lags", r.features.command_lags);
      s("arm_coupling", r.features.arm_coupling);
      s("tracking_error", r.features.tracking_error);
      s("joint_channel", r.joint_channel);
      s.Child("force", [&](auto& f) {
        f("enabled", r.force.enabled);
        f("command_positions", r.force.command_positions);
        f("damping", r.force.damping);
      });
      s("settle_error", r.settle_error);
      s("settle_steps", r.settle_steps);
      s("ridge", r.ridge);
      s("subtract_trace_median", r.subtract_trace_median);
      s("min_sigma", r.min_sigma);
      s("sigma_quantile", r.sigma_quantile);
      s("target_false_positive_rate", r.target_false_positive_rate);
      s("quantile", r.quantile);
      s("off_quantile", r.off_quantile);
      s("margin", r.margin);
      s("min_on_threshold", r.min_on_threshold);
      s("off_ratio", r.off_ratio);
      s("min_steps", r.min_steps);
      s("max_gap", r.max_gap);
      s("release_steps", r.release_steps);
      s("scrub_release_steps", c.scrub_release_steps);
      s("scrub_pad_before", c.scrub_pad_before);
      s("scrub_trim_after", c.scrub_trim_after);
      s.Child("sample_rule", [&](auto& q) {  // samples inside the step (labeller.h)
        q("samples", r.sample_rule.samples);
        q("min_run", r.sample_rule.min_run);
        q("max_gap", r.sample_rule.max_gap);
        q("pad_before", r.sample_rule.pad_before);
        q("pad_after", r.sample_rule.pad_after);
        q("trim_after", r.sample_rule.trim_after);
      });
    });
  });
  v.Child("preprocessing", [&](auto& s) { BindPreprocess(s, c.preprocessing); });
  v.Child("other_person", [&](auto& s) { BindPerson(s, c.other_person); });
  v.Child("training", [&](auto& s) { BindTrainer(s, c.training, c.training_seeds); });
  v("evaluate_dirt", c.evaluate_dirt);
  v.Child("dirt", [&](auto& s) {
    s("objects", c.dirt.objects);
    s("dirty_scenes_per_object", c.dirt.dirty_scenes_per_object);
    s("clean_scenes_per_object", c.dirt.clean_scenes_per_object);
    s("first_seed", c.dirt.first_seed);
    s("hit_radius", c.dirt.hit_radius);
    s("dirt_level", c.dirt.dirt_level);
    s("wrist_jitter", c.dirt.wrist_jitter);
    s("figures", c.dirt.figures);
  });
}

template <typename V>
void BindAblation(V& v, AblationConfig& c) {
  v("phases", c.phases);
  v("objects", c.objects);
  v("seeds", c.seeds);
  v("first_seed", c.first_seed);
  v("training_seeds", c.training_seeds);
  v("conditions", c.conditions);
  v.Child("solver", [&](auto& s) { BindSolver(s, c.solver); });
  v.List("more_solvers", c.more_solvers, SolverSpec{},
         [](auto& s, SolverSpec& one) { BindSolver(s, one); });
  v("threads", c.threads, FieldRole::kRunOnly);
  v("person", c.wash.person);
  v.Child("controller", [&](auto& s) {
    robot::washing::WashControllerOptions& o = c.wash.controller;
    s("iterations", o.controller.budget.max_iterations);
    s("beta_s", o.controller.objective.beta_s);
    s("beta_u", o.controller.objective.beta_u);
    s("beta_p", o.controller.objective.beta_p);
    s("horizon", o.controller.objective.horizon);
    s("delta_window", o.controller.objective.delta_window);
    s("max_delta", o.controller.objective.max_delta);
    s("abort_threshold", o.abort_threshold);
    s("rinse_steps", o.rinse_steps);
    s("scrub_steps", o.scrub_steps);
    s("velocity_scale", o.velocity_scale);
    s("max_retries", o.max_retries);
    s("start_at_reference", o.start_at_reference);
    s("guided_approach", o.guided_approach);
    s("p_feedback", o.p_feedback);
    s("commit_u", o.commit_u);
    s("anchor_radius", o.anchor_radius);
  });
  v.Child("references", [&](auto& s) {
    s("below_spout", c.wash.references.below_spout);
    s("sponge_face", c.wash.references.sponge_face);
    s("press", c.wash.references.press);
    s("redetect_every", c.wash.references.redetect_every);
    s("approach_steps", c.wash.references.approach_steps);
    s("approach_height", c.wash.references.approach_height);
  });
  v.Child("recovery", [&](auto& s) {
    s("place_height", c.wash.recovery.place_height);
    s("max_tilt", c.wash.recovery.max_tilt);
    s("max_ik_solves", c.wash.recovery.max_ik_solves);
    s("speed_fraction", c.wash.recovery.speed_fraction);
  });
  v.Child("success", [&](auto& s) {
    s("max_splash", c.wash.success.outcome.max_splash);
    s("min_coverage", c.wash.success.outcome.min_coverage);
    s("max_hard_time", c.wash.success.outcome.max_hard_time);
    s("max_light_share", c.wash.success.outcome.max_light_share);
    s("near_drop_slip", c.wash.success.outcome.near_drop_slip);
    s("min_dirt_removed", c.wash.success.min_dirt_removed);
  });
  v.Child("sim", [&](auto& s) {
    s("torso_lift", c.wash.sim.torso_lift);
    s("scene_seed_offset", c.wash.sim.scene_seed_offset);
    s.Child("grasp", [&](auto& g) { BindGrasp(g, c.wash.sim.sim.grasp); });
    s("sponge_over", c.wash.sim.sim.sponge_over);
    s.Child("person", [&](auto& g) { BindPerson(g, c.wash.sim.sim.person); });  // the watcher
  });
}

// `value` as JSON through its binder (which takes a reference, hence the copy).
template <class T>
nlohmann::json WrittenJson(T value, void (*bind)(JsonWriter&, T&)) {
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(&j);
  bind(w, value);
  return j;
}

}  // namespace

nlohmann::json SceneConfigJson(const robot::sim::SimOptions& sim, double torso_lift) {
  robot::sim::SimOptions s = sim;
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(&j);
  w("torso_lift", torso_lift);
  w.Child("grasp", [&](auto& g) { BindGrasp(g, s.grasp); });
  w("sponge_over", s.sponge_over);
  return j;
}

PrepareConfig LoadPrepareConfig(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path, "config");
  PrepareConfig c;
  c.other_person = DefaultOtherPerson();
  YamlReader r(Section(root, path, ""));
  BindPrepare(r, c);
  r.Skip("washing");  // LoadAblationConfig's
  r.Finish();
  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error(path + ": " + error);
  return c;
}

nlohmann::json PrepareConfigJson(const PrepareConfig& config) {
  return WrittenJson(config, BindPrepare<JsonWriter>);
}

AblationConfig LoadAblationConfig(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path, "config");
  AblationConfig c = DefaultAblationConfig();
  YamlReader r(Section(root ? root["washing"] : YAML::Node(), path, "washing"));
  BindAblation(r, c);
  r.Finish();
  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error(path + ": washing: " + error);
  return c;
}

std::vector<ConfigKey> PrepareConfigKeys() {
  PrepareConfig c;
  c.other_person = DefaultOtherPerson();
  std::vector<ConfigKey> keys;
  KeyLister l(&keys);
  BindPrepare(l, c);
  return keys;
}

std::vector<ConfigKey> AblationConfigKeys() {
  AblationConfig c = DefaultAblationConfig();
  std::vector<ConfigKey> keys;
  KeyLister l(&keys, "washing");
  BindAblation(l, c);
  return keys;
}

std::string RobotKeyReference() {
  return "<!-- written by `assistopt robot keys > docs/config/robot_keys.md`; the test "
         "RobotConfig.TheKeyReferenceIsCurrent fails when it is stale -->\n"
         "# Keys of a robot config (`experiments/robot/*.yaml`)\n\n"
         "Every key is optional; the default is the struct's. `robot prepare` reads the top "
         "level, `robot ablation` the `washing` map. Role *result*: the key can change data, "
         "models or numbers; *run only*: it changes how a run executes.\n\n"
         "## robot prepare\n\n" +
         KeyReferenceMarkdown(PrepareConfigKeys()) + "\n## robot ablation\n\n" +
         KeyReferenceMarkdown(AblationConfigKeys());
}

nlohmann::json SolverSpecJson(const SolverSpec& solver) {
  return WrittenJson(solver, BindSolver<JsonWriter>);
}

nlohmann::json AblationConfigJson(const AblationConfig& config) {
  return WrittenJson(config, BindAblation<JsonWriter>);
}

}  // namespace assistopt::experiments
