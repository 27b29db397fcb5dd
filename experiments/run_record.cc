#include "experiments/run_record.h"

#include <unistd.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/message.h"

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
  for (const std::string& f : folders) {
    const std::string path = f + "/" + name;
    try {
      runs.emplace_back(f, nlohmann::json::parse(core::ReadFile(path)));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not valid JSON: " + core::ClipForMessage(e.what(), 200));
    }
  }
  return runs;
}

}  // namespace assistopt::experiments
