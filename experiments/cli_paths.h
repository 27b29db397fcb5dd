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

// An output prefix (PREFIX.md, PREFIX.json): not blank, not ending in a folder separator,
// and neither file an existing folder ('' wrote ./.json: hostile input, 2026-12-24).
inline CLI::Validator OutputPrefix() {
  return CLI::Validator(
      [](std::string& p) -> std::string {
        if (p.find_first_not_of(" \t\r\n") == std::string::npos)
          return "an empty output prefix would write ./.md and ./.json";
        if (p.back() == '/')
          return "'" + p + "' is a folder, not a prefix (PREFIX.md, PREFIX.json)";
        for (const char* ext : {".md", ".json"})
          if (const std::string e = internal::CheckOutput(p + ext, false); !e.empty()) return e;
        return "";
      },
      "PREFIX");
}

// A finite number in [lo, hi] (in (lo, hi] when lower_open). CLI::Range lets NaN through, since
// every comparison with it is false ("--threshold nan" titled a report "under nan").
inline CLI::Validator NumberIn(double lo, double hi, bool lower_open = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return "'" + text + "' is not a number";
        if (!(lower_open ? v > lo : v >= lo) || !(v <= hi))
          return text + " is outside " + (lower_open ? "(" : "[") + CLI::detail::to_string(lo) +
                 ", " + CLI::detail::to_string(hi) + "]";
        return "";
      },
      lower_open ? "(LO, HI]" : "[LO, HI]");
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
