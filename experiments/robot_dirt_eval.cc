#include "experiments/robot_dirt_eval.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/random.h"
#include "experiments/robot_collect.h"
#include "robot/sim/dishes.h"
#include "robot/sim/sim_pr2.h"

namespace assistopt::experiments {
namespace {

using robot::Arm;

struct Shot {
  std::string object;
  unsigned long long seed = 0;
  bool dirty = true;
  bool found = false, hit = false;
  double distance = std::numeric_limits<double>::infinity();  // to the nearest dirty cell, m
  double seconds = 0;
};

// Distance in the dish plane from a point (dish frame) to the nearest dirty cell.
double NearestDirt(const robot::sim::DishSurface& s, const Eigen::Vector2d& p, double level) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < s.grid(); ++i)
    for (int j = 0; j < s.grid(); ++j)
      if (s.InOutline(i, j) && s.Dirt(i, j) >= level)
        best = std::min(best, (s.CellCenter(i, j) - p).norm());
  return best;
}

Shot TakeShot(const DirtEvalOptions& o, const std::string& object, unsigned long long seed,
              bool dirty, const std::string& figure) {
  const robot::Pr2Model model({.torso_lift = 0.2});
  robot::sim::SimOptions so;
  so.seed = seed;
  so.object = object;
  so.person.enabled = false;
  if (!dirty) so.surface.dirt_patches = 0;
  robot::sim::SimPr2 sim(model, so);
  // A different hold of the dish per scene: a random wrist offset, tracked for 1.5 s.
  core::Rng rng(seed * 7 + 11);
  robot::ArmVector q = robot::sim::SimPr2::DefaultStart(model, Arm::kRight);
  for (int j = 4; j < 7; ++j) q[j] += rng.Uniform(-o.wrist_jitter, o.wrist_jitter);
  sim.CommandArm(Arm::kRight, q, 1.0);
  sim.Wait(1.5);
  robot::ObjectBox box;
  robot::RgbImage image;
  std::string error;
  if (!sim.GetObjectBox(&box, &error) || !sim.GetCameraImage(&image, &error))
    throw std::runtime_error("dirt evaluation: " + object + " seed " + std::to_string(seed) + ": " +
                             error);
  Shot shot{object, seed, dirty};
  const auto t0 = std::chrono::steady_clock::now();
  robot::washing::DirtDebug debug;
  const robot::washing::DirtDetection d =
      robot::washing::DetectDirt(image, box, o.detector, figure.empty() ? nullptr : &debug);
  shot.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  shot.found = d.found;
  if (d.found) {
    const Eigen::Vector3d local = sim.DishPose().inverse() * d.point;
    shot.distance = NearestDirt(sim.surface(), local.head<2>(), o.dirt_level);
    shot.hit = dirty && shot.distance <= o.hit_radius;
  }
  if (!figure.empty()) robot::washing::WriteDirtFigure(image, d, debug, figure);
  return shot;
}

// Wilson 95% interval of k successes in n.
std::pair<double, double> Wilson(int k, int n) {
  if (n == 0) return {0, 0};
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double c = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z * z / n);
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

std::string Pct(double v) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << 100 * v << "%";
  return s.str();
}

}  // namespace

bool DirtEvalOptions::IsValid(std::string* error) const {
  std::string m;
  if (dirty_scenes_per_object < 1 || dirty_scenes_per_object > 1000)
    m = "dirty_scenes_per_object is outside [1, 1000]";
  else if (clean_scenes_per_object < 0 || clean_scenes_per_object > 1000)
    m = "clean_scenes_per_object is outside [0, 1000]";
  else if (!(hit_radius > 0 && hit_radius < 0.2))
    m = "hit_radius is outside (0, 0.2) m";
  else if (!(dirt_level > 0 && dirt_level <= 1))
    m = "dirt_level is outside (0, 1]";
  else if (!(wrist_jitter >= 0 && wrist_jitter < 1))
    m = "wrist_jitter is outside [0, 1) rad";
  else if (!detector.IsValid(&m))
    m = "detector: " + m;
  else {
    try {
      ResolveObjects(objects);
    } catch (const std::invalid_argument& e) {
      m = std::string("objects: ") + e.what();
    }
  }
  if (m.empty()) return true;
  if (error) *error = m;
  return false;
}

nlohmann::json EvaluateDirtDetection(const DirtEvalOptions& o, const std::string& out,
                                     const nlohmann::json& run_record) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("dirt evaluation: " + error);
  std::filesystem::create_directories(out);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Shot> shots;
  int figures = 0;
  const std::vector<std::string> names = ResolveObjects(o.objects);
  for (const std::string& name : names) {
    const robot::sim::DishSpec& dish = robot::sim::FindDish(name);
    for (int k = 0; k < o.dirty_scenes_per_object + o.clean_scenes_per_object; ++k) {
      const bool dirty = k < o.dirty_scenes_per_object;
      const std::string figure = dirty && k == 0 && figures < o.figures
                                     ? out + "/dirt_" + dish.name + ".png"
                                     : std::string();
      figures += figure.empty() ? 0 : 1;
      shots.push_back(TakeShot(o, dish.name, o.first_seed + k, dirty, figure));
    }
  }
  nlohmann::json per_object = nlohmann::json::array();
  int dirty = 0, hits = 0, found_dirty = 0, clean = 0, invented = 0;
  double seconds = 0;
  for (const std::string& name : names) {
    const robot::sim::DishSpec& dish = robot::sim::FindDish(name);
    int d = 0, h = 0, f = 0, c = 0, inv = 0;
    for (const Shot& s : shots) {
      if (s.object != dish.name) continue;
      seconds += s.seconds;
      if (s.dirty) {
        ++d;
        h += s.hit;
        f += s.found;
      } else {
        ++c;
        inv += s.found;
      }
    }
    per_object.push_back({{"object", dish.name},
                          {"training", dish.training},
                          {"dirty_images", d},
                          {"hits", h},
                          {"found", f},
                          {"clean_images", c},
                          {"invented", inv}});
    dirty += d, hits += h, found_dirty += f, clean += c, invented += inv;
  }
  const auto [lo, hi] = Wilson(hits, dirty);
  nlohmann::json j = {
      {"run", run_record},
      {"dirty_images", dirty},
      {"hits", hits},
      {"hit_rate", dirty ? static_cast<double>(hits) / dirty : 0.0},
      {"hit_rate_wilson95", {lo, hi}},
      {"found_on_dirty", found_dirty},
      {"clean_images", clean},
      {"invented_on_clean", invented},
      {"hit_radius_m", o.hit_radius},
      {"dirt_level", o.dirt_level},
      {"detector_ms_mean", shots.empty() ? 0.0 : 1e3 * seconds / shots.size()},
      {"wall_seconds",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
      {"objects", per_object}};
  std::ostringstream md;
  md << "# Dirt detection on the simulated head camera\n\n"
     << "Canny edges inside the dish's projected outline, clustered, centroid of the largest "
        "cluster mapped onto the dish's upper surface (robot/washing/dirt_detector.h). A hit: "
        "the detected point lies within "
     << o.hit_radius * 100
     << " cm (the sponge radius) of "
        "a surface cell still carrying dirt >= "
     << o.dirt_level
     << " (simulator ground truth). "
        "Scenes: dirt layout, the dish's hold (wrist offsets up to "
     << o.wrist_jitter << " rad) and recognition noise vary with the seed.\n\n"
     << "**Hits: " << hits << " / " << dirty << " = "
     << Pct(static_cast<double>(hits) / std::max(1, dirty)) << " [" << Pct(lo) << ", " << Pct(hi)
     << "] (95% Wilson); invented points on clean dishes: " << invented << " / " << clean
     << ".** Goal: >= 95% hits, 0 invented.\n\n"
     << "| object | set | dirty images | found | hits | clean images | invented |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const nlohmann::json& r : per_object) {
    md << "| " << r["object"].get<std::string>() << " | "
       << (r["training"].get<bool>() ? "training" : "test") << " | " << r["dirty_images"] << " | "
       << r["found"] << " | " << r["hits"] << " | " << r["clean_images"] << " | " << r["invented"]
       << " |\n";
  }
  md << "\nDetector time per image: " << j["detector_ms_mean"].get<double>() << " ms; wall "
     << j["wall_seconds"].get<double>() << " s. Run: git "
     << run_record.value("git", std::string("?")) << "\n";
  core::WriteFileAtomically(out + "/dirt.json", j.dump(2) + "\n");
  core::WriteFileAtomically(out + "/dirt.md", md.str());
  std::cout << "dirt: " << hits << "/" << dirty << " hits, " << invented << "/" << clean
            << " invented on clean dishes\n";
  return j;
}

}  // namespace assistopt::experiments
