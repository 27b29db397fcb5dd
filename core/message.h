// Error messages quote what they found in a file; a hostile file can make that a
// megabyte (issue 15 D12: a 5 MB header line reached stderr whole). Quotes go through
// ClipForMessage.
#pragma once

#include <charconv>
#include <string>
#include <string_view>

namespace assistopt::core {

// A double for a message, in the shortest text that reads back to the same value ("0.1",
// "1e+308", "-0.5", "inf", "nan"). std::to_string printed 1e308 as 309 digits and 1e-7 as
// "0.000000" (hostile input, 2026-12-24), which hid the value the message was about.
inline std::string NumberText(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof(b), v);
  return std::string(b, r.ptr);
}

// `text` when it has at most `max` characters, else its first `max` and "... (N characters)".
inline std::string ClipForMessage(std::string_view text, size_t max = 80) {
  if (text.size() <= max) return std::string(text);
  return std::string(text.substr(0, max)) + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace assistopt::core
