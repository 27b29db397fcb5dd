#include "toy2d/oracle.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <unordered_set>

#include "toy2d/control.h"

namespace assistopt::toy2d {

namespace {

struct Node {
  Eigen::Vector2d position;
  int t;
  int parent;
  int action;
};

// Replays a fixed list of controls, then the straight line.
class PlanSource final : public ControlSource {
 public:
  PlanSource(const GameConfig& game, std::vector<Eigen::Vector2d> plan)
      : game_(game), plan_(std::move(plan)) {}
  Eigen::VectorXd Act(const Observation& s, int t, StepExtras* /*extras*/) override {
    if (t < static_cast<int>(plan_.size())) return plan_[t];
    return StraightLineControl(game_, s.agent, game_.nominal_speed);
  }

 private:
  const GameConfig& game_;
  std::vector<Eigen::Vector2d> plan_;
};

}  // namespace

bool OracleConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "toy2d::OracleConfig." + why;
    return false;
  };
  if (!std::isfinite(speed)) return fail("speed must be finite");
  if (headings < 3) return fail("headings must be >= 3");
  if (!(resolution > 0.0)) return fail("resolution must be > 0");
  if (!(safety >= 0.0)) return fail("safety must be >= 0");
  if (max_expansions < 1) return fail("max_expansions must be >= 1");
  return true;
}

OracleResult PlanOracle(const GameConfig& config, long long seed, const OracleConfig& oracle) {
  std::string error;
  if (!config.IsValid(&error) || !oracle.IsValid(&error)) throw std::invalid_argument(error);
  const auto start_time = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector2d> path = ObstaclePath(config, seed, config.max_steps);
  const core::Box box = config.ControlBox();

  std::vector<Eigen::Vector2d> actions;
  const double speed = oracle.speed > 0.0 ? oracle.speed : config.nominal_speed;
  for (int k = 0; k < oracle.headings; ++k) {
    const double a = 2.0 * std::numbers::pi * k / oracle.headings;
    Eigen::VectorXd u = Eigen::Vector2d(speed * std::cos(a), speed * std::sin(a));
    box.Project(u);
    actions.push_back(u);
  }
  if (oracle.allow_wait) actions.push_back(Eigen::Vector2d::Zero());
  double max_step = 0.0;
  for (const auto& u : actions) max_step = std::max(max_step, config.dt * u.norm());

  const double clearance = config.touch_distance() + oracle.safety;
  auto heuristic = [&](const Eigen::Vector2d& p) {
    return std::ceil(std::max(0.0, (p - config.goal()).norm() - config.goal_radius) / max_step);
  };
  auto key = [&](const Eigen::Vector2d& p, int t) {
    const auto cx = static_cast<std::uint64_t>(std::llround(p.x() / oracle.resolution) + 4096);
    const auto cy = static_cast<std::uint64_t>(std::llround(p.y() / oracle.resolution) + 4096);
    return (static_cast<std::uint64_t>(t) << 32) | (cx << 16) | cy;
  };
  auto reached = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    const Eigen::Vector2d d = to - from, g = config.goal() - from;
    const double len2 = d.squaredNorm();
    const double a = len2 > 0.0 ? std::clamp(g.dot(d) / len2, 0.0, 1.0) : 0.0;
    return (from + a * d - config.goal()).norm() <= config.goal_radius;
  };

  std::vector<Node> nodes;
  nodes.push_back({config.start(), 0, -1, -1});
  using Entry = std::tuple<double, double, int>;  // f, h, node
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  open.push({heuristic(config.start()), heuristic(config.start()), 0});
  std::unordered_set<std::uint64_t> closed;
  OracleResult result;
  int goal_node = -1, best_node = 0;
  double best_h = heuristic(config.start());
  while (!open.empty() && result.expansions < oracle.max_expansions) {
    const auto [f, h, index] = open.top();
    open.pop();
    const Node node = nodes[index];
    if (!closed.insert(key(node.position, node.t)).second) continue;
    ++result.expansions;
    if (h < best_h) best_h = h, best_node = index;
    if (node.t >= config.max_steps) continue;
    bool done = false;
    for (int a = 0; a < static_cast<int>(actions.size()); ++a) {
      Eigen::Vector2d next = node.position + config.dt * actions[a];
      if (config.clamp_agent_to_arena) next = next.cwiseMax(0.0).cwiseMin(config.arena_size);
      const int t = node.t + 1;
      if ((next - path[t]).norm() < clearance) continue;
      if (closed.count(key(next, t))) continue;
      nodes.push_back({next, t, index, a});
      const int child = static_cast<int>(nodes.size()) - 1;
      if (reached(node.position, next)) {
        goal_node = child;
        done = true;
        break;
      }
      const double hc = heuristic(next);
      open.push({t + hc, hc, child});
    }
    if (done) break;
  }
  result.found = goal_node >= 0;
  std::vector<Eigen::Vector2d> plan;
  for (int i = result.found ? goal_node : best_node; nodes[i].parent >= 0; i = nodes[i].parent) {
    plan.push_back(actions[nodes[i].action]);
  }
  std::reverse(plan.begin(), plan.end());
  PlanSource source(config, std::move(plan));
  result.episode = RunEpisode(config, source, seed);
  result.found = result.found && result.episode.success();
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

}  // namespace assistopt::toy2d
