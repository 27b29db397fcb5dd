// Shared by the libFuzzer targets: a per-process scratch folder for loaders that read
// files, and the rule every target checks — bad input may only ever be a C++ exception
// (a clear error); a crash, a sanitizer report, a hang or a runaway allocation is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/atomic_file.h"

namespace assistopt::fuzz {

inline std::string ScratchDir(const char* target) {
  static const std::string dir = [&] {
    const auto d = std::filesystem::temp_directory_path() /
                   (std::string("assistopt_fuzz_") + target + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace assistopt::fuzz
