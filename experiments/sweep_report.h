// The sweep's reporters (issue 12 item 3): tradeoff.json, tradeoff.md and the figure
// script, each written from the SweepResult that RunSweep computed. Nothing here trains
// or evaluates; a reporter reads the result and the records in it.
#pragma once

#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "experiments/sweep.h"

namespace assistopt::experiments {

// What a whole-plan run (RunSweep, MergeSweep) computed: the plan, every record of its
// records file (earlier invocations' too) and this invocation's counts and timings.
struct SweepResult {
  const SweepConfig* config = nullptr;
  const std::vector<SweepPoint>* points = nullptr;  // the expanded plan (ExpandGrid)
  nlohmann::json run;                   // RunRecord of this invocation (git, host, cpu, ...)
  std::vector<nlohmann::json> records;  // file order; the last record of an (id, split) wins
  std::vector<std::pair<std::string, std::string>> selected;  // SelectOnValidation
  size_t validation_evaluated = 0;                            // by this invocation
  size_t validation_skipped = 0;                              // already recorded
  size_t test_evaluated = 0;
  size_t models = 0;         // model jobs of the plan
  int models_trained = 0;    // by this invocation
  double model_seconds = 0;  // training or loading this invocation's models
  double validation_seconds = 0;
  double test_seconds = 0;
  std::chrono::steady_clock::time_point started;  // the "seconds" fields count from here
};

// tradeoff.json's content: the run record, the seeds, the paper's points and per method
// its grid, every point's validation metrics and the selected point's test metrics.
nlohmann::json SweepJson(const SweepResult& result);

// tradeoff.md: the headline table (each method's selected point on test) and every
// point's validation row. `json` is SweepJson(result).
std::string SweepMarkdown(const SweepResult& result, const nlohmann::json& json);

// Writes tradeoff.md, tradeoff.json (with `json`'s "seconds" set to the total time) and
// the figures (plots/tradeoff.py) into `out`.
void WriteSweepReport(const SweepResult& result, const std::string& out, nlohmann::json* json);

// "beta_p=10, epsilon=4.0" for {"evaluation.beta_p": "10", ...} (section prefixes dropped),
// "(base)" when empty. Also the sweep's progress lines.
std::string SweepOverridesText(const nlohmann::json& overrides);

// "[first, end)".
std::string SeedRangeText(const SeedRange& range);

}  // namespace assistopt::experiments
