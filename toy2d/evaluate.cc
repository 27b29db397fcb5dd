#include "toy2d/evaluate.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <thread>

#include "core/parallel_for.h"
#include "toy2d/learned_control.h"

namespace assistopt::toy2d {
namespace {

double MeanFinite(const std::vector<double>& v, double* count) {
  double sum = 0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  if (count) *count = n;
  return n ? sum / n : 0.0;
}

}  // namespace

GradientDiagnostic ComputeGradientDiagnostic(const std::vector<EpisodeResult>& episodes,
                                             const GameConfig& game, double near_clearance) {
  GradientDiagnostic d;
  const DirectionDiagnostic share =
      AwayFromObstacle(episodes, game.agent_radius, game.obstacle_radius, near_clearance,
                       "neg_grad_p_x", "neg_grad_p_y");
  double sum_cos = 0.0;
  int n = 0;
  for (const EpisodeResult& r : episodes) {
    const auto ix = r.extras.find("neg_grad_p_x"), iy = r.extras.find("neg_grad_p_y");
    if (ix == r.extras.end() || iy == r.extras.end()) continue;
    for (int t = 0; t < r.steps; ++t) {
      const Eigen::Vector2d away = r.agent[t] - r.obstacle[t];
      if (away.norm() - game.agent_radius - game.obstacle_radius >= near_clearance) continue;
      const Eigen::Vector2d dir(ix->second[t], iy->second[t]);
      if (!dir.allFinite() || dir.squaredNorm() == 0.0 || away.squaredNorm() == 0.0) continue;
      sum_cos += dir.dot(away) / (dir.norm() * away.norm());
      ++n;
    }
  }
  d.near_steps = share.steps;
  d.mean_cosine = n ? sum_cos / n : 0.0;
  d.share_away = share.share;
  d.share_ci = share.ci;
  return d;
}

EvaluationResult Evaluate(const std::vector<const core::AutoregressiveModel*>& models,
                          const GameConfig& game, const EvaluationOptions& options) {
  std::string why;
  if (!options.controller.IsValid(&why)) throw std::invalid_argument(why);
  if (!options.optimizer)
    throw std::invalid_argument(
        "toy2d::Evaluate: no optimizer factory (No BP is core::NoOptimizer, solver 'none')");
  const int episodes = options.episodes;
  EvaluationResult result;
  result.episodes.resize(episodes);
  // One game per worker thread (its Box2D world is reused from episode to episode).
  std::vector<std::unique_ptr<Game>> games(std::max(1, options.threads));
  core::ParallelFor(episodes, options.threads, [&](int i, int w) {
    if (!games[w]) games[w] = std::make_unique<Game>(game);
    // A fresh solver per episode, so no solver state (a sampler's RNG) crosses episodes:
    // results do not depend on the number of workers.
    LearnedControl source(models, game, options.controller, options.optimizer());
    result.episodes[i] = RunEpisode(*games[w], source, options.first_seed + i);
  });
  result.metrics = ComputeMetrics(result.episodes);
  double n_p = 0, n_ms = 0, sum_p = 0, sum_ms = 0, high = 0;
  for (const auto& e : result.episodes) {
    double c1 = 0, c2 = 0;
    const auto& p = e.extras.at("p_pred");
    const double mp = MeanFinite(p, &c1);
    sum_p += mp * c1;
    n_p += c1;
    for (double v : p) high += v >= 0.5;
    const double ms = MeanFinite(e.extras.at("control_ms"), &c2);
    sum_ms += ms * c2;
    n_ms += c2;
    for (double a : e.extras.at("abort")) result.aborts += a > 0.5;
  }
  result.mean_p_pred = n_p ? sum_p / n_p : 0.0;
  result.share_p_pred_high = n_p ? high / n_p : 0.0;
  result.control_ms_per_step = n_ms ? sum_ms / n_ms : 0.0;
  result.gradient = ComputeGradientDiagnostic(result.episodes, game, options.diagnostic_clearance);
  return result;
}

EvaluationResult Pool(const std::vector<EvaluationResult>& parts) {
  EvaluationResult pooled;
  double n = 0;
  for (const auto& p : parts) {
    pooled.episodes.insert(pooled.episodes.end(), p.episodes.begin(), p.episodes.end());
    const double k = static_cast<double>(p.episodes.size());
    pooled.mean_p_pred += k * p.mean_p_pred;
    pooled.share_p_pred_high += k * p.share_p_pred_high;
    pooled.control_ms_per_step += k * p.control_ms_per_step;
    pooled.aborts += p.aborts;
    n += k;
  }
  pooled.mean_p_pred /= n;
  pooled.share_p_pred_high /= n;
  pooled.control_ms_per_step /= n;
  pooled.metrics = ComputeMetrics(pooled.episodes);
  // The diagnostic pooled over the near steps of every part.
  double cos = 0, away = 0;
  for (const auto& p : parts) {
    cos += p.gradient.mean_cosine * p.gradient.near_steps;
    away += p.gradient.share_away * p.gradient.near_steps;
    pooled.gradient.near_steps += p.gradient.near_steps;
  }
  const int near = pooled.gradient.near_steps;
  pooled.gradient.mean_cosine = near ? cos / near : 0.0;
  pooled.gradient.share_away = near ? away / near : 0.0;
  pooled.gradient.share_ci = WilsonInterval(static_cast<int>(std::lround(away)), near);
  return pooled;
}

}  // namespace assistopt::toy2d
