// Markdown reports of `robot prepare`, drawn from its JSON results only (so they can be
// re-made from the results folder).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace assistopt::experiments {

std::string FormatG(double v, int digits = 6);
// labelling.md from labelling.json.
std::string LabellingMarkdown(const nlohmann::json& labelling);
// data.md from data.json.
std::string DataMarkdown(const nlohmann::json& data);

}  // namespace assistopt::experiments
