// Argument validators for the CLI, run before any work, with the option's name (CLI11 adds
// it): output paths (issue 15 D3: an empty or blank --out, or one naming the wrong kind of
// thing) and seeds (D15).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

namespace assistopt::experiments {

namespace internal {
inline std::string CheckOutput(const std::string& path, bool folder) {
  if (path.find_first_not_of(" \t\r\n") == std::string::npos)
    return "an empty output path would write into the current or the root folder";
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::exists(st)) {
    if (folder && !std::filesystem::is_directory(st))
      return "'" + path + "' exists and is not a folder";
    if (!folder && std::filesystem::is_directory(st))
      return "'" + path + "' is a folder, not a file";
  }
  return "";
}
}  // namespace internal

// A folder written into (created when missing).
inline CLI::Validator OutputFolder() {
  return CLI::Validator([](std::string& p) { return internal::CheckOutput(p, true); }, "FOLDER");
}
// A file written (atomically) in place.
inline CLI::Validator OutputFile() {
  return CLI::Validator([](std::string& p) { return internal::CheckOutput(p, false); }, "FILE");
}

// A seed: a whole number in [0, 2^53] (issue 15 D15: "-1" became 18446744073709551615).
inline CLI::Validator SeedValue() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || text.size() > 16 || std::stoull(text) > (1ull << 53))
          return "seed '" + text + "' is not a whole number in [0, 2^53]";
        return "";
      },
      "SEED");
}

}  // namespace assistopt::experiments
