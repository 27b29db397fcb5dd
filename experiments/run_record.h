// Every run records itself: seed, git SHA, host, CPU, compiler, time, config.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace assistopt::experiments {

// {"seed", "git", "host", "cpu", "compiler", "started_utc", "config"}.
nlohmann::json RunRecord(long long seed, const nlohmann::json& config);

// The checkout's HEAD SHA (with "-dirty" when tracked files changed), or "unknown".
std::string GitDescribe();

}  // namespace assistopt::experiments
