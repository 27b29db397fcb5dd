#include "robot/washing/assist_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/intervals.h"
#include "core/random.h"

namespace assistopt::robot::washing {

double RocAuc(const std::vector<double>& score, const std::vector<int>& label) {
  if (score.size() != label.size())
    throw std::invalid_argument("RocAuc: " + std::to_string(score.size()) + " scores for " +
                                std::to_string(label.size()) + " labels");
  std::vector<size_t> order(score.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return score[a] < score[b]; });
  // Mann-Whitney U with mid-ranks for ties.
  double rank_sum = 0;
  long long positives = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && score[order[j]] == score[order[i]]) ++j;
    const double mid_rank = 0.5 * (i + 1 + j);  // ranks i+1..j
    for (size_t k = i; k < j; ++k) {
      const int l = label[order[k]];
      if (l != 0 && l != 1) throw std::invalid_argument("RocAuc: a label is not 0 or 1");
      if (l == 1) {
        rank_sum += mid_rank;
        ++positives;
      }
    }
    i = j;
  }
  const long long negatives = static_cast<long long>(score.size()) - positives;
  if (positives == 0 || negatives == 0) return std::nan("");
  return (rank_sum - 0.5 * positives * (positives + 1)) /
         (static_cast<double>(positives) * negatives);
}

PooledAuc EpisodeBootstrapAuc(const std::vector<std::vector<double>>& scores,
                              const std::vector<std::vector<int>>& labels, int resamples,
                              uint64_t seed) {
  if (scores.size() != labels.size())
    throw std::invalid_argument("EpisodeBootstrapAuc: " + std::to_string(scores.size()) +
                                " episodes of scores for " + std::to_string(labels.size()) +
                                " of labels");
  if (resamples < 1) throw std::invalid_argument("EpisodeBootstrapAuc: resamples < 1");
  std::vector<size_t> episodes;
  for (size_t e = 0; e < scores.size(); ++e) {
    if (scores[e].size() != labels[e].size())
      throw std::invalid_argument("EpisodeBootstrapAuc: episode " + std::to_string(e) + " has " +
                                  std::to_string(scores[e].size()) + " scores for " +
                                  std::to_string(labels[e].size()) + " labels");
    if (!scores[e].empty()) episodes.push_back(e);
  }
  auto pooled = [&](const std::vector<size_t>& pick) {
    std::vector<double> s;
    std::vector<int> l;
    for (size_t e : pick) {
      s.insert(s.end(), scores[e].begin(), scores[e].end());
      l.insert(l.end(), labels[e].begin(), labels[e].end());
    }
    return RocAuc(s, l);
  };
  PooledAuc r;
  for (size_t e : episodes) {
    r.steps += static_cast<long long>(labels[e].size());
    r.positives += std::count(labels[e].begin(), labels[e].end(), 1);
  }
  r.auc = pooled(episodes);
  r.lower = r.upper = std::nan("");
  if (!std::isfinite(r.auc)) return r;  // no episode, or one class only
  core::Rng rng(seed);
  std::vector<double> draws;
  std::vector<size_t> pick(episodes.size());
  for (int b = 0; b < resamples; ++b) {
    for (size_t& e : pick) e = episodes[rng.Below(episodes.size())];
    const double a = pooled(pick);
    if (std::isfinite(a)) draws.push_back(a);  // a draw without one class has no AUC
  }
  if (draws.empty()) return r;
  r.lower = core::SampleQuantile(draws, 0.025);
  r.upper = core::SampleQuantile(std::move(draws), 0.975);
  return r;
}

Anticipation AnticipatedPushes(const std::vector<double>& p_pred, const std::vector<int>& label,
                               int window_steps, double threshold) {
  if (p_pred.size() != label.size())
    throw std::invalid_argument("AnticipatedPushes: " + std::to_string(p_pred.size()) +
                                " predictions for " + std::to_string(label.size()) + " labels");
  if (window_steps < 0) throw std::invalid_argument("AnticipatedPushes: window_steps < 0");
  Anticipation a;
  const int T = static_cast<int>(label.size());
  for (int t = 0; t < T; ++t) {
    if (label[t] != 1 || (t > 0 && label[t - 1] == 1)) continue;
    ++a.pushes;
    for (int k = std::max(0, t - window_steps); k <= t; ++k) {
      if (p_pred[k] >= threshold) {
        ++a.anticipated;
        break;
      }
    }
  }
  return a;
}

Alarms& Alarms::operator+=(const Alarms& o) {
  steps += o.steps;
  alarms += o.alarms;
  at_push += o.at_push;
  push_within += o.push_within;
  return *this;
}

Alarms ThresholdAlarms(const std::vector<double>& p_pred, const std::vector<int>& label,
                       int window_steps, double threshold) {
  if (p_pred.size() != label.size())
    throw std::invalid_argument("ThresholdAlarms: " + std::to_string(p_pred.size()) +
                                " predictions for " + std::to_string(label.size()) + " labels");
  if (window_steps < 0) throw std::invalid_argument("ThresholdAlarms: window_steps < 0");
  for (int l : label)
    if (l != 0 && l != 1)
      throw std::invalid_argument("ThresholdAlarms: label " + std::to_string(l) + " is not 0/1");
  Alarms a;
  const int T = static_cast<int>(label.size());
  for (int t = 1; t < T; ++t) {
    ++a.steps;
    if (!(p_pred[t] >= threshold)) continue;
    ++a.alarms;
    if (label[t] == 1) ++a.at_push;
    for (int k = t; k <= std::min(T - 1, t + window_steps); ++k) {
      if (label[k] == 1) {
        ++a.push_within;
        break;
      }
    }
  }
  return a;
}

}  // namespace assistopt::robot::washing
