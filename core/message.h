// Error messages quote what they found in a file; a hostile file can make that a
// megabyte (issue 15 D12: a 5 MB header line reached stderr whole). Quotes go through
// ClipForMessage.
#pragma once

#include <string>
#include <string_view>

namespace assistopt::core {

// `text` when it has at most `max` characters, else its first `max` and "... (N characters)".
inline std::string ClipForMessage(std::string_view text, size_t max = 80) {
  if (text.size() <= max) return std::string(text);
  return std::string(text.substr(0, max)) + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace assistopt::core
