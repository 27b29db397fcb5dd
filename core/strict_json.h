// Parsing a JSON file the project wrote (a model header, a dataset manifest, a trial record)
// without letting a hand-edited or corrupt one say two things at once. nlohmann::json keeps
// the last of a repeated key without a word, so a header with "hidden": 39 and "hidden": 40
// loaded as whichever came last; and a NUL byte inside the text passed unremarked (hostile
// input, 2026-12-24: both model files loaded).
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

namespace assistopt::core {

// `text` parsed as JSON. Throws std::invalid_argument saying why when it is not valid JSON
// (nlohmann's message, clipped), holds a NUL byte (with its offset), or repeats a key inside
// one object (with the key and its object's path, e.g. "key 'hidden' appears twice in
// (top level)" or "... in normalizer").
nlohmann::json ParseStrictJson(std::string_view text);

}  // namespace assistopt::core
