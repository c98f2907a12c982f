// Shared by the YAML loaders of the sim library (objects, error conditions).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "robust_grasp_primitive/sim/object_catalog.h"  // ConfigError

namespace robust_grasp_primitive {
namespace sim {

/// Parses `text`; a syntax error becomes a ConfigError "SOURCE: line N: malformed YAML: ...".
inline YAML::Node loadYamlText(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": line " + std::to_string(e.mark.line + 1) +
                      ": malformed YAML: " + e.msg);
  }
}

}  // namespace sim
}  // namespace robust_grasp_primitive
