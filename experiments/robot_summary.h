// `assistopt robot summary`: several washing ablations (each folder's washing.json) in one
// table per phase, every row set against its own run's No BP row on the goal: the
// person needed at least 50% less often, with disjoint 95% intervals. The checks of issue 11
// (receding horizon, exploration, the wary person, ...) each wrote their own washing.json;
// this is their verdict side by side, with the success, drop and abort figures that say what
// a lower share cost.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace assistopt::experiments {

// runs: (label, parsed washing.json), in row order. Throws std::runtime_error naming the run
// and the field when a washing.json lacks what the table needs.
std::string AblationSummaryTable(const std::vector<std::pair<std::string, nlohmann::json>>& runs);

}  // namespace assistopt::experiments
