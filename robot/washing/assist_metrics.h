// How well a model's predicted assistance rate p_pred foretells the labelled p
// (issue: "whether p is learnable from x"): per-step ROC AUC, and the share of pushes
// that the model saw coming.
#pragma once

#include <cstdint>
#include <vector>

namespace assistopt::robot::washing {

// Area under the ROC curve of `score` for the 0/1 `label` (ties count one half), i.e.
// the probability that a random positive step scores above a random negative one.
// Returns NaN when either class is empty. Throws std::invalid_argument on a size
// mismatch or a label that is not 0/1.
double RocAuc(const std::vector<double>& score, const std::vector<int>& label);

// The per-step AUC of steps pooled over episodes, with a 95% interval from a bootstrap over
// the episodes (the steps of one episode are not independent: an episode is resampled whole),
// percentile method, `resamples` draws from `seed`. Episodes with no step are ignored. auc
// and the bounds are NaN when either class is empty (in the data or in every draw).
struct PooledAuc {
  double auc = 0, lower = 0, upper = 0;
  long long steps = 0, positives = 0;
};
PooledAuc EpisodeBootstrapAuc(const std::vector<std::vector<double>>& scores,
                              const std::vector<std::vector<int>>& labels, int resamples = 500,
                              uint64_t seed = 1);

struct Anticipation {
  int pushes = 0;       // maximal runs of label = 1
  int anticipated = 0;  // with p_pred >= threshold at some step in [start - window, start]
  double share() const { return pushes ? static_cast<double>(anticipated) / pushes : 0.0; }
};

// p_pred[t] is the model's prediction of p_t made from x_1..x_{t-1}; a push starting
// at step s is anticipated when max p_pred over [s - window_steps, s] >= threshold.
Anticipation AnticipatedPushes(const std::vector<double>& p_pred, const std::vector<int>& label,
                               int window_steps, double threshold = 0.5);

// The steps where p_pred reaches `threshold` (the washing controller aborts there: paper
// 0.8), and how many of them the labels bear out. A model that is sure of help the person
// does not give aborts a wash that needed none.
struct Alarms {
  int steps = 0;        // scored steps (t >= 1: p_pred[0] is no prediction)
  int alarms = 0;       // p_pred >= threshold
  int at_push = 0;      // ... and label 1 at that step
  int push_within = 0;  // ... and label 1 at that step or one of the next window_steps
  double rate() const { return steps ? static_cast<double>(alarms) / steps : 0.0; }
  double precision() const { return alarms ? static_cast<double>(at_push) / alarms : 0.0; }
  double precision_within() const {
    return alarms ? static_cast<double>(push_within) / alarms : 0.0;
  }
  Alarms& operator+=(const Alarms& o);
};

// Same conventions as AnticipatedPushes; throws std::invalid_argument on a size mismatch,
// a negative window or a label that is not 0/1.
Alarms ThresholdAlarms(const std::vector<double>& p_pred, const std::vector<int>& label,
                       int window_steps, double threshold);

}  // namespace assistopt::robot::washing
