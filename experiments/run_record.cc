#include "experiments/run_record.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/message.h"
#include "core/strict_json.h"

namespace assistopt::experiments {

namespace {

std::string Run(const char* command) {
  std::string out;
  FILE* pipe = popen(command, "r");
  if (!pipe) return out;
  std::array<char, 256> buf;
  while (fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

}  // namespace

std::string GitDescribe() {
  const std::string sha = Run("git rev-parse HEAD 2>/dev/null");
  if (sha.empty()) return "unknown";
  const std::string dirty = Run("git status --porcelain --untracked-files=no 2>/dev/null");
  return dirty.empty() ? sha : sha + "-dirty";
}

nlohmann::json RunRecord(long long seed, const nlohmann::json& config) {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"seed", seed},
          {"git", GitDescribe()},
          {"host", host},
          {"cpu", CpuModel()},
          {"cores", static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN))},
          {"compiler", __VERSION__},
          {"started_utc", when},
          {"config", config}};
}

std::vector<std::pair<std::string, nlohmann::json>> ReadResultsOfFolders(
    const std::vector<std::string>& folders, const std::string& name) {
  std::vector<std::pair<std::string, nlohmann::json>> runs;
  std::set<std::filesystem::path> seen;
  for (const std::string& f : folders) {
    const std::string path = f + "/" + name;
    if (!seen.insert(std::filesystem::weakly_canonical(std::filesystem::absolute(f))).second)
      throw std::runtime_error(f + ": given twice (its rows would be counted twice)");
    try {
      runs.emplace_back(f, core::ParseStrictJson(core::ReadFile(path)));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
  }
  return runs;
}

void RefuseOutputAmongInputs(const std::string& out, const std::vector<std::string>& inputs,
                             const std::string& what) {
  namespace fs = std::filesystem;
  const fs::path o = fs::weakly_canonical(fs::absolute(out));
  for (const std::string& input : inputs) {
    const fs::path i = fs::weakly_canonical(fs::absolute(input));
    const auto [end, rest] = std::mismatch(i.begin(), i.end(), o.begin(), o.end());
    if (o == i || (end == i.end() && fs::is_directory(i)))
      throw std::invalid_argument(what + ": --out " + out + " would overwrite the input " + input);
  }
}

}  // namespace assistopt::experiments
