// The experiments' one train -> label -> save sequence: every command that trains a model
// (toy2d reproduce / train, the sweep, robot prepare) goes through it, so every model file
// carries the same metadata (training_seed, epochs_run, best_epoch, plus the caller's).
#pragma once

#include <map>
#include <string>

#include "core/episode.h"
#include "core/trainer.h"

namespace assistopt::experiments {

// Trains on `data` with `options`, writes options.seed, the epochs run, the best epoch and
// `metadata` into the model's metadata, and saves it to `path` atomically (core::SaveModel).
// Returns the training result (its model already labelled).
core::TrainingResult TrainAndSaveModel(const core::Dataset& data,
                                       const core::TrainerOptions& options,
                                       const std::map<std::string, std::string>& metadata,
                                       const std::string& path);

}  // namespace assistopt::experiments
