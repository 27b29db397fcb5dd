// Files are written atomically: to a temporary file beside the target, flushed,
// then renamed over it, so a reader never sees a half-written file.
#pragma once

#include <string>
#include <string_view>

namespace assistopt::core {

// Throws std::runtime_error naming the path on any I/O failure. Creates the
// parent directory when missing.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// Reads a whole file; throws std::runtime_error naming the path.
std::string ReadFile(const std::string& path);

}  // namespace assistopt::core
