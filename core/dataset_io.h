// The on-disk dataset format, written so that a user can produce it from their
// own robot logs (docs/dataset_format.md):
//
//   DIR/manifest.json   {"format": "assistopt-dataset", "version": 1,
//                        "layout": {"s_robot": [...], "s_obj": [...], "u": [...], "p": "p"},
//                        "episodes": [{"file": "episode_0000.csv", "task": "toy2d",
//                                      "object": "", "seed": 7, "outcome": "success",
//                                      "extra": {...}}, ...]}
//   DIR/episode_0000.csv  header row: the layout's names in any order (extra
//                         columns are ignored); one row per step, numbers only.
//
// Loading throws std::runtime_error naming the file, line and column of the
// first problem. Every file is written atomically.
#pragma once

#include <string>

#include "core/episode.h"

namespace assistopt::core {

inline constexpr int kDatasetFormatVersion = 1;

void SaveDataset(const Dataset& dataset, const std::string& directory);
Dataset LoadDataset(const std::string& directory);

// One episode CSV on its own (header = layout names).
void SaveEpisodeCsv(const Episode& episode, const Layout& layout, const std::string& path);
StepMatrix LoadEpisodeCsv(const std::string& path, const Layout& layout);

}  // namespace assistopt::core
