#include "experiments/robot_collect.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "core/message.h"
#include "robot/sim/dishes.h"
#include "robot/sim/outcome.h"
#include "robot/washing/trajectories.h"

namespace assistopt::experiments {

using robot::WashPhase;

bool SimCollectOptions::IsValid(std::string* error) const {
  if (!(torso_lift >= 0 && torso_lift <= 0.33)) {
    if (error) *error = "torso_lift = " + core::NumberText(torso_lift) + " m is outside [0, 0.33]";
    return false;
  }
  if (steps < 0 || steps > 100000) {
    if (error) *error = "steps = " + std::to_string(steps) + " is outside [0, 100000]";
    return false;
  }
  if (!robot::washing::ExplorationIsValid(explore_std, explore_correlation, error)) return false;
  if (effort_samples < 1 || effort_samples > robot::kMaxEffortSamples) {
    if (error)
      *error = "effort_samples = " + std::to_string(effort_samples) + " is outside [1, " +
               std::to_string(robot::kMaxEffortSamples) + "]";
    return false;
  }
  return sim.IsValid(error);
}

std::string TrialOutcome(WashPhase phase, const robot::sim::SimMetrics& m,
                         const std::string& driver_outcome) {
  if (m.dropped) return "dropped";
  if (driver_outcome != "completed") return driver_outcome;
  return robot::sim::JudgeOutcome(m, phase).failed ? "failed" : "ok";
}

robot::washing::TrialRunner MakeSimTrialRunner(const SimCollectOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("collect (simulator): " + error);
  return [options](WashPhase phase, const std::string& object, int trial, unsigned long long seed,
                   bool person) {
    using namespace robot;
    Pr2Model model({.torso_lift = options.torso_lift});
    sim::SimOptions so = options.sim;
    so.seed = seed + options.scene_seed_offset;
    so.object = object;
    so.person.enabled = person;
    sim::SimPr2 robot(model, so);
    washing::WashingHooks hooks;
    hooks.on_phase = [&](WashPhase p) { robot.SetPhase(p); };
    hooks.assistance = [&](double a, double b) { return robot.AssistedBetween(a, b) ? 1.0 : 0.0; };
    hooks.assistance_wrench = [&](double a, double b) { return robot.PersonWrenchBetween(a, b); };
    washing::EpisodeRecord rec;
    if (phase == WashPhase::kRinse) {
      washing::RinseOptions ro;
      ro.seed = seed;
      ro.object = object;
      ro.frames = 0;
      ro.explore_std = options.explore_std;
      ro.explore_correlation = options.explore_correlation;
      ro.effort_samples = options.effort_samples;
      if (options.steps > 0) ro.steps = options.steps;
      rec = washing::RunRinse(robot, {robot.sink().spout, robot.sink().handle}, ro, hooks);
    } else {
      washing::ScrubOptions sc;
      sc.seed = seed;
      sc.object = object;
      sc.frames = 0;
      sc.explore_std = options.explore_std;
      sc.explore_correlation = options.explore_correlation;
      sc.effort_samples = options.effort_samples;
      if (options.steps > 0) sc.steps = options.steps;
      sc.sponge_face = sim::SpongeGeometry{}.face();
      rec = washing::RunScrub(robot, sc, hooks);
    }
    const core::Layout layout = core::Layout::Washing();
    const core::StepMatrix& x = rec.episode.x;
    const int T = static_cast<int>(x.rows());
    washing::TrialRecord r;
    r.phase = phase;
    r.object = object;
    r.trial = trial;
    r.seed = seed;
    r.person = person;
    r.time = rec.times;
    r.start_position = rec.start_position;
    r.start_effort = rec.start_effort;
    r.start_box = Eigen::Map<const Eigen::VectorXd>(rec.start_box.data(), 10);
    r.effort = x.middleCols(layout.s_robot().begin, 14);
    r.box = x.middleCols(layout.s_obj().begin, 10);
    r.position = x.middleCols(layout.u().begin, 14);
    r.command.resize(T, 14);
    for (int t = 0; t < T; ++t) r.command.row(t) = rec.commands[t].transpose();
    r.sampled_effort = rec.sampled_effort;
    r.p_wrench = rec.person_wrench;
    r.p_true.resize(T);
    for (int t = 0; t < T; ++t) r.p_true[t] = x(t, layout.p_index());
    const sim::SimMetrics m = robot.Metrics();
    r.outcome = TrialOutcome(phase, m, rec.episode.outcome);
    // MuJoCo resets its data (time back to 0) when the integration becomes unstable; such
    // a trial's steps after the reset are not a washing trial.
    for (size_t t = 1; t < rec.times.size(); ++t)
      if (!(rec.times[t] > rec.times[t - 1])) r.outcome = "sim_diverged";
    r.metrics = {{"splash", m.splash},
                 {"coverage", m.coverage},
                 {"dirt_left", m.dirt_left},
                 {"dish_displacement_m", m.dish_displacement},
                 {"dish_rotation_rad", m.dish_rotation},
                 {"max_sponge_force_n", m.max_sponge_force},
                 {"hard_time_s", m.hard_time},
                 {"light_time_s", m.light_time},
                 {"press_time_s", m.press_time},
                 {"pushes", static_cast<double>(robot.assistance().size())},
                 {"ik_failures", static_cast<double>(rec.ik_failures)},
                 {"clamped_commands", static_cast<double>(rec.clamped_commands)},
                 {"faucet_failures", static_cast<double>(rec.faucet_failures)},
                 {"refused_commands", static_cast<double>(rec.refused_commands)}};
    const robot::sim::TaskOutcome judged = robot::sim::JudgeOutcome(m, phase);
    for (const auto& [name, flag] : {std::pair{"fail_splash", judged.splash},
                                     {"fail_unrinsed", judged.unrinsed},
                                     {"fail_too_hard", judged.too_hard},
                                     {"fail_too_light", judged.too_light},
                                     {"fail_near_drop", judged.near_drop}})
      r.metrics[name] = flag ? 1.0 : 0.0;
    std::map<std::string, int> reasons;
    for (const sim::AssistEvent& e : robot.assistance()) ++reasons[e.reason];
    for (const auto& [reason, n] : reasons) r.metrics["pushes_" + reason] = n;
    return r;
  };
}

std::vector<std::string> ResolveObjects(const std::string& spec) {
  if (spec == "training") return robot::sim::DishNames(true, false);
  if (spec == "test") return robot::sim::DishNames(false, true);
  if (spec == "all") return robot::sim::DishNames(true, true);
  std::vector<std::string> out;
  std::stringstream in(spec);
  std::string name;
  while (std::getline(in, name, ',')) {
    robot::sim::FindDish(name);  // throws naming the unknown name and the known ones
    // Twice the same dish counted its trials twice ("1 already done" on an empty folder).
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw std::invalid_argument("objects: '" + name + "' is listed twice");
    out.push_back(name);
  }
  if (out.empty()) throw std::invalid_argument("objects: '" + spec + "' names no object");
  return out;
}

}  // namespace assistopt::experiments
