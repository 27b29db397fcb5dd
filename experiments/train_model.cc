#include "experiments/train_model.h"

#include "core/model.h"

namespace assistopt::experiments {

core::TrainingResult TrainAndSaveModel(const core::Dataset& data,
                                       const core::TrainerOptions& options,
                                       const std::map<std::string, std::string>& metadata,
                                       const std::string& path) {
  core::TrainingResult r = core::Trainer(options).Train(data);
  auto& m = r.model.metadata();
  m["training_seed"] = std::to_string(options.seed);
  m["epochs_run"] = std::to_string(r.history.size());
  m["best_epoch"] = std::to_string(r.best_epoch);
  for (const auto& [key, value] : metadata) m[key] = value;
  core::SaveModel(r.model, path);
  return r;
}

}  // namespace assistopt::experiments
