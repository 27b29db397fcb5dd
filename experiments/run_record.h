// Every run records itself: seed, git SHA, host, CPU, compiler, time, config.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace assistopt::experiments {

// {"seed", "git", "host", "cpu", "compiler", "started_utc", "config"}.
nlohmann::json RunRecord(long long seed, const nlohmann::json& config);

// The checkout's HEAD SHA (with "-dirty" when tracked files changed), or "unknown".
std::string GitDescribe();

// The results file `name` (e.g. "washing.json") of each folder, parsed, as (folder, JSON) in
// the folders' order: what the summary commands set side by side. Throws std::runtime_error
// naming the file when it cannot be read or is not valid JSON.
// Also strict: a repeated key or a folder given twice is an error (hostile input, 2026-12-24).
std::vector<std::pair<std::string, nlohmann::json>> ReadResultsOfFolders(
    const std::vector<std::string>& folders, const std::string& name);

// Throws std::invalid_argument when `out` is one of `inputs`, or lies inside one that is a
// folder (the same file by another path included): a summary's --out named its own
// washing.json, and `toy2d train --out` a dataset's manifest.json, and replaced them.
void RefuseOutputAmongInputs(const std::string& out, const std::vector<std::string>& inputs,
                             const std::string& what);

}  // namespace assistopt::experiments
