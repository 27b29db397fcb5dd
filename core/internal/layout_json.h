// Layout <-> JSON, shared by the model and dataset file formats (private to core).
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "core/layout.h"

namespace assistopt::core::internal {

inline nlohmann::json LayoutToJson(const Layout& layout) {
  return {{"s_robot", layout.s_robot_names()},
          {"s_obj", layout.s_obj_names()},
          {"u", layout.u_names()},
          {"p", layout.p_name()}};
}

// `where` names the file for error messages.
inline Layout LayoutFromJson(const nlohmann::json& j, const std::string& where) {
  try {
    return Layout(j.at("s_robot").get<std::vector<std::string>>(),
                  j.at("s_obj").get<std::vector<std::string>>(),
                  j.at("u").get<std::vector<std::string>>(), j.at("p").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": field 'layout' is malformed: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": field 'layout' is invalid: " + e.what());
  }
}

}  // namespace assistopt::core::internal
