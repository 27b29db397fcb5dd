#include "toy2d/metrics.h"

#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "toy2d/runner.h"

namespace assistopt::toy2d {

EpisodeOutcome OutcomeOf(const EpisodeResult& result) {
  return {result.reached, result.touched, result.steps};
}

Metrics ComputeMetrics(const std::vector<EpisodeOutcome>& outcomes, double confidence) {
  Metrics m;
  m.episodes = static_cast<int>(outcomes.size());
  std::vector<double> reached_steps;
  double all_steps = 0.0;
  for (const auto& o : outcomes) {
    m.reached += o.reached;
    m.avoided += !o.touched;
    m.reached_and_avoided += o.reached && !o.touched;
    if (o.reached) reached_steps.push_back(o.steps);
    all_steps += o.steps;
  }
  const double n = std::max(1, m.episodes);
  m.reach_rate = m.reached / n;
  m.avoid_rate = m.avoided / n;
  m.reach_and_avoid_rate = m.reached_and_avoided / n;
  m.reach_ci = WilsonInterval(m.reached, m.episodes, confidence);
  m.avoid_ci = WilsonInterval(m.avoided, m.episodes, confidence);
  m.reach_and_avoid_ci = WilsonInterval(m.reached_and_avoided, m.episodes, confidence);
  m.mean_steps_ci = MeanTInterval(reached_steps, confidence);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (reached_steps.empty()) {
    m.mean_steps = m.std_steps = nan;
  } else {
    m.mean_steps =
        std::accumulate(reached_steps.begin(), reached_steps.end(), 0.0) / reached_steps.size();
    double ss = 0.0;
    for (double v : reached_steps) ss += (v - m.mean_steps) * (v - m.mean_steps);
    m.std_steps = reached_steps.size() > 1 ? std::sqrt(ss / (reached_steps.size() - 1)) : 0.0;
  }
  m.mean_steps_all = m.episodes > 0 ? all_steps / m.episodes : nan;
  return m;
}

Metrics ComputeMetrics(const std::vector<EpisodeResult>& results, double confidence) {
  std::vector<EpisodeOutcome> outcomes;
  outcomes.reserve(results.size());
  for (const auto& r : results) outcomes.push_back(OutcomeOf(r));
  return ComputeMetrics(outcomes, confidence);
}

DirectionDiagnostic AwayFromObstacle(const std::vector<EpisodeResult>& results, double agent_radius,
                                     double obstacle_radius, double near_clearance,
                                     const std::string& dx_key, const std::string& dy_key,
                                     double confidence) {
  DirectionDiagnostic d;
  for (const EpisodeResult& r : results) {
    const auto ix = r.extras.find(dx_key), iy = r.extras.find(dy_key);
    if (ix == r.extras.end() || iy == r.extras.end()) continue;
    for (int t = 0; t < r.steps; ++t) {
      const Eigen::Vector2d away = r.agent[t] - r.obstacle[t];
      if (away.norm() - agent_radius - obstacle_radius >= near_clearance) continue;
      const Eigen::Vector2d dir(ix->second[t], iy->second[t]);
      if (!dir.allFinite() || dir.squaredNorm() == 0.0) continue;
      ++d.steps;
      d.away += dir.dot(away) > 0.0;
    }
  }
  d.share = d.steps ? double(d.away) / d.steps : 0.0;
  d.ci = WilsonInterval(d.away, d.steps, confidence);
  return d;
}

std::string Metrics::Describe() const {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  auto rate = [&](const char* name, double r, const Interval& ci) {
    os << name << ' ' << 100.0 * r << "% [" << 100.0 * ci.lower << ", " << 100.0 * ci.upper << "] ";
  };
  rate("reach", reach_rate, reach_ci);
  rate("avoid", avoid_rate, avoid_ci);
  rate("reach&avoid", reach_and_avoid_rate, reach_and_avoid_ci);
  os << "steps " << mean_steps << " [" << mean_steps_ci.lower << ", " << mean_steps_ci.upper
     << "] (n=" << episodes << ")";
  return os.str();
}

}  // namespace assistopt::toy2d
