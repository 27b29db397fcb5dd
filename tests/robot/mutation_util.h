// Seeded byte mutations for the loaders that the sanitizer/fuzz build leaves out (the
// PR2 task is not built there; issue 15): the property the libFuzzer targets check —
// bad input is a C++ exception, never a crash — run on a fixed set of mutants in the
// main build. Deterministic: the same seed gives the same mutants.
#pragma once

#include <random>
#include <string>

namespace assistopt::testing {

// 1 to 4 edits of `text`: overwrite a byte, insert one, delete a run, duplicate a run,
// or put a digit, sign, quote or separator somewhere (the characters parsers care about).
inline std::string Mutate(const std::string& text, std::mt19937_64* rng) {
  std::string s = text;
  static const char kSpecial[] = "0123456789-+.eE,\"{}[]:\n nan inf 1e999 ";
  const int edits = 1 + static_cast<int>((*rng)() % 4);
  for (int k = 0; k < edits; ++k) {
    const size_t at = s.empty() ? 0 : (*rng)() % s.size();
    const size_t len = 1 + (*rng)() % 16;
    switch ((*rng)() % 5) {
      case 0:
        if (!s.empty()) s[at] = static_cast<char>((*rng)() % 256);
        break;
      case 1:
        s.insert(s.begin() + static_cast<long>(at), static_cast<char>((*rng)() % 256));
        break;
      case 2:
        s.erase(at, len);
        break;
      case 3:
        s.insert(at, s.substr(at, len));
        break;
      default:
        s.insert(at, 1, kSpecial[(*rng)() % (sizeof(kSpecial) - 1)]);
        break;
    }
  }
  return s;
}

}  // namespace assistopt::testing
