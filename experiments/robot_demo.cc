#include "experiments/robot_demo.h"

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/message.h"
#include "experiments/plot_script.h"
#include "robot/sim/outcome.h"
#include "robot/washing/figures.h"

namespace assistopt::experiments {

using namespace robot;
using namespace robot::washing;

bool DemoOptions::IsValid(std::string* error) const {
  if (phase != WashPhase::kRinse && phase != WashPhase::kScrub) {
    if (error) *error = std::string("phase '") + ToString(phase) + "' is not one of rinse, scrub";
    return false;
  }
  try {
    sim::FindDish(object);
  } catch (const std::invalid_argument& e) {
    if (error) *error = e.what();
    return false;
  }
  if (steps < 0 || steps > 100000) {
    if (error) *error = "steps = " + std::to_string(steps) + " is outside [0, 100000]";
    return false;
  }
  if (phase == WashPhase::kRinse && steps != 0 && steps < 12) {
    if (error) *error = "steps = " + std::to_string(steps) + " is below 12, the shortest rinse";
    return false;
  }
  if (!(torso_lift >= 0 && torso_lift <= 0.33)) {
    if (error) *error = "torso_lift = " + core::NumberText(torso_lift) + " m is outside [0, 0.33]";
    return false;
  }
  return true;
}

DemoResult RunDemo(const DemoOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("robot demo: " + error);
  const auto t0 = std::chrono::steady_clock::now();
  Pr2Model model({.torso_lift = o.torso_lift});
  sim::SimOptions so;
  so.seed = o.seed;
  so.object = o.object;
  so.person.enabled = o.person;
  sim::SimPr2 robot(model, so);
  WashingHooks hooks;
  hooks.on_phase = [&](WashPhase p) { robot.SetPhase(p); };
  hooks.assistance = [&](double a, double b) { return robot.AssistedBetween(a, b) ? 1.0 : 0.0; };
  DemoResult r;
  r.options = o;
  if (o.phase == WashPhase::kRinse) {
    RinseOptions ro;
    ro.seed = o.seed;
    ro.object = o.object;
    if (o.steps > 0) ro.steps = o.steps;
    SinkGeometry sink;
    sink.spout = robot.sink().spout;
    sink.handle = robot.sink().handle;
    r.record = RunRinse(robot, sink, ro, hooks);
  } else {
    ScrubOptions sc;
    sc.seed = o.seed;
    sc.object = o.object;
    if (o.steps > 0) sc.steps = o.steps;
    sc.sponge_face = sim::SpongeGeometry{}.face();
    r.record = RunScrub(robot, sc, hooks);
  }
  r.metrics = robot.Metrics();
  r.events = robot.assistance();
  if (r.metrics.dropped) r.record.episode.outcome = "dropped";
  const core::Layout layout = core::Layout::Washing();
  const int T = r.record.episode.length();
  double p = 0;
  for (int t = 0; t < T; ++t) p += r.record.episode.x(t, layout.p_index());
  r.assistance_share = T ? p / T : 0.0;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.sim_steps_per_second = r.metrics.wall_time > 0 ? r.metrics.steps / r.metrics.wall_time : 0.0;
  return r;
}

void WriteDemo(const DemoResult& r, const std::string& dir, const std::string& run_record_json) {
  // A prepared phase folder (<prepared>/scrub: its taught dataset, models and labeller) is not a
  // demo's: `--out` there cut a 90-episode dataset to one (hostile input, 2026-12-24).
  for (const char* prepared : {"labeller.json", "models"})
    if (std::filesystem::exists(dir + "/" + prepared))
      throw std::invalid_argument("robot demo: " + dir + " holds " + prepared +
                                  " (a prepared phase folder): its dataset is not a demo's to "
                                  "replace; choose another --out");
  std::filesystem::create_directories(dir);
  core::Dataset ds;
  ds.layout = core::Layout::Washing();
  ds.episodes.push_back(r.record.episode);
  core::SaveDataset(ds, dir + "/dataset");
  nlohmann::json j;
  j["phase"] = ToString(r.options.phase);
  j["object"] = r.options.object;
  j["seed"] = r.options.seed;
  j["steps"] = r.record.episode.length();
  j["person"] = r.options.person;
  j["torso_lift"] = r.options.torso_lift;
  const sim::SimMetrics& m = r.metrics;
  j["metrics"] = {{"splash", m.splash},
                  {"rays_hit_dish", m.rays_hit},
                  {"rays_splashed", m.rays_splashed},
                  {"coverage", m.coverage},
                  {"dirt_left", m.dirt_left},
                  {"dish_displacement_m", m.dish_displacement},
                  {"dish_rotation_rad", m.dish_rotation},
                  {"dropped", m.dropped},
                  {"max_sponge_force_n", m.max_sponge_force},
                  {"assistance_share", r.assistance_share},
                  {"pushes", r.events.size()},
                  {"ik_failures", r.record.ik_failures},
                  {"clamped_commands", r.record.clamped_commands},
                  {"faucet_failures", r.record.faucet_failures},
                  {"refused_commands", r.record.refused_commands},
                  {"hard_time_s", m.hard_time},
                  {"light_time_s", m.light_time},
                  {"press_time_s", m.press_time},
                  {"max_grasp_load", m.max_grasp_load},
                  {"slip_fraction", m.slip_fraction}};
  j["driver_outcome"] = r.record.episode.outcome;  // completed / commands_refused / faucet_failed
  const sim::TaskOutcome outcome = sim::JudgeOutcome(m, r.options.phase);
  j["outcome"] = {{"failed", outcome.failed}, {"reasons", outcome.Reasons()}};
  nlohmann::json by_reason = nlohmann::json::object();
  for (const sim::AssistEvent& e : r.events) {
    by_reason[e.reason] = by_reason.value(e.reason, 0) + 1;
  }
  j["pushes_by_reason"] = by_reason;
  j["timing"] = {{"sim_time_s", m.sim_time},
                 {"physics_steps", m.steps},
                 {"sim_steps_per_second", r.sim_steps_per_second},
                 {"ik_seconds", r.record.ik_seconds},
                 {"wall_seconds", r.wall_seconds}};
  j["run"] = nlohmann::json::parse(run_record_json.empty() ? "{}" : run_record_json);
  core::WriteFileAtomically(dir + "/metrics.json", j.dump(2) + "\n");
  std::ostringstream csv;
  csv << "begin_s,end_s,arm,reason,dir_x,dir_y,dir_z\n";
  for (const sim::AssistEvent& e : r.events) {
    csv << e.begin << "," << e.end << "," << ArmName(e.arm) << "," << e.reason << ","
        << e.direction.x() << "," << e.direction.y() << "," << e.direction.z() << "\n";
  }
  core::WriteFileAtomically(dir + "/assistance.csv", csv.str());
  if (!r.record.frames.empty())
    WriteFramesPng(r.record.frames, r.record.frame_steps, dir + "/frames.png");
  DrawPlotScript("demo_efforts.py", dir);  // efforts.png from dataset/ and metrics.json
}

}  // namespace assistopt::experiments
