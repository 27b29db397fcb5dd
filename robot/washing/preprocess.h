// The washing data's preprocessing and augmentation (paper section 4.2), in training and,
// identically, at run time.
//
// Every function works on x rows in a core::Layout (Layout::Washing(): [s_robot (14
// torques) | s_obj (10) | u (14 angles) | p]). The training transform of one episode is
//   1. smoothing: s_robot,t <- mean(s_robot,k for k = max(0, t - w + 1) .. t)   (w = 3:
//      "a moving average over three frames"; trailing, so the robot can do the same live;
//      the first w - 1 steps average what exists);
//   2. filtering: s_robot,t <- s_robot,t * (1 - p_t)  (paper: s_robot^filtered), applied to
//      the smoothed torques, with the raw (unfiltered) torques feeding the average.
// s_obj, u and p are unchanged. Augmentation (training only) adds `augment_copies` copies of
// every episode with u + N(0, augment_u_std^2) per entry (paper: "Gaussian noise" on u).
//
// Run time: p_t is not known when x_t is assembled. LivePreprocessor uses the p that the
// caller puts in the row, which by the controller's convention (docs/method.md, "p fed
// with x_t") is the model's prediction of p_t made at step t - 1 (0 at the first step);
// with live_p = kZero it uses 0 (no filtering at run time). With the same rows, live output
// equals the batch transform row for row.
#pragma once

#include <string>
#include <vector>

#include "core/episode.h"
#include "core/layout.h"
#include "core/model.h"
#include "core/random.h"

namespace assistopt::robot::washing {

enum class LiveP { kRow, kZero };

struct PreprocessConfig {
  int smoothing_window = 3;  // frames of the trailing moving average of s_robot (paper: 3); 1 = off
  bool filter_by_p = true;   // s_robot * (1 - p) (paper eq. in 4.2)
  LiveP live_p = LiveP::kRow;  // the p of the filter at run time (see the header)
  // Augmentation (training only; the paper gives no count or std).
  int augment_copies = 0;       // noisy copies of each episode, 0..100
  double augment_u_std = 0.01;  // rad, std of the noise added to u
  unsigned long long augment_seed = 1;
  bool keep_original = true;               // the unperturbed episodes stay in the set
  bool IsValid(std::string* error) const;  // names the field
};

// JSON; parsing is strict (every key required, no unknown key, types checked) and throws
// std::runtime_error naming the key ("preprocess JSON:
// key 'smoothing_window': must be an integer", "... key 'bogus': unknown key").
std::string PreprocessConfigToJson(const PreprocessConfig& config);
PreprocessConfig PreprocessConfigFromJson(const std::string& text);
// Equal in the fields that change what the model sees at run time (smoothing_window,
// filter_by_p, live_p); augmentation only shapes training.
bool SameRunTimeTransform(const PreprocessConfig& a, const PreprocessConfig& b);

// ---- single steps (x: T x layout.dim(); throw std::invalid_argument on a width mismatch)
core::StepMatrix SmoothRobotState(const core::StepMatrix& x, const core::Layout& layout,
                                  int window);
core::StepMatrix FilterRobotStateByP(const core::StepMatrix& x, const core::Layout& layout);
// u + N(0, std^2), drawn row by row, column by column from `rng`.
core::StepMatrix AddControlNoise(const core::StepMatrix& x, const core::Layout& layout, double std,
                                 core::Rng& rng);

// Smoothing then filtering of one episode (metadata kept; extra["preprocessing"] = JSON).
core::Episode PreprocessEpisode(const core::Episode& episode, const core::Layout& layout,
                                const PreprocessConfig& config);
// Originals (if keep_original) then, per episode in order, its copies (extra["augment_copy"]
// = 1..n); copy k of episode e draws from Rng(seed) advanced in that order, so one seed
// gives one data set. Raw data: augment first, then PreprocessDataset.
std::vector<core::Episode> AugmentEpisodes(const std::vector<core::Episode>& episodes,
                                           const core::Layout& layout,
                                           const PreprocessConfig& config);
// Validates, augments, then preprocesses every episode.
core::Dataset PreprocessDataset(const core::Dataset& data, const PreprocessConfig& config);

// ---- the same transform, step by step at run time
class LivePreprocessor {
 public:
  // Throws std::invalid_argument on a bad config.
  LivePreprocessor(const PreprocessConfig& config, core::Layout layout);
  // Raw row x_t (p entry: see the header) -> the row the model is fed.
  Eigen::VectorXd Step(const Eigen::VectorXd& x_raw);
  void Reset() { history_.clear(); }

 private:
  PreprocessConfig config_;
  core::Layout layout_;
  std::vector<Eigen::VectorXd> history_;  // the last window - 1 raw s_robot
};

// ---- the model file's record of it
inline constexpr char kPreprocessMetadataKey[] = "washing.preprocessing";
void StorePreprocessConfig(core::AutoregressiveModel& model, const PreprocessConfig& config);
// Throws std::runtime_error when the key is missing or its JSON is bad.
PreprocessConfig StoredPreprocessConfig(const core::AutoregressiveModel& model);
// Throws std::runtime_error, quoting both JSONs, when the model was trained with a run-time
// transform other than `applied` (or records none).
void RequireMatchingPreprocess(const core::AutoregressiveModel& model,
                               const PreprocessConfig& applied);

}  // namespace assistopt::robot::washing
