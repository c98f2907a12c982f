// Controller configuration for grasp_bench: the same keys as grasp_primitive_node's ~
// parameters (config/grasp_primitive.yaml), so that a bench and a node run the same
// thresholds.
#pragma once

#include <string>

#include "robust_grasp_primitive/core/naive_controller.h"
#include "robust_grasp_primitive/core/robust_controller.h"

namespace robust_grasp_primitive {
namespace bench {

struct ControllerConfigs {
  RobustConfig robust;
  NaiveConfig naive;
};

/// Reads a YAML document with optional `robust:` and `naive:` maps of config fields (the
/// node's parameter file: its own top-level scalar parameters are left to the node). Fields
/// not named keep their value in *out. Returns "" or one line naming the key and the problem;
/// *out is untouched on error.
std::string loadControllerConfigYaml(const std::string& yaml_text, ControllerConfigs* out);
std::string loadControllerConfigFile(const std::string& path, ControllerConfigs* out);

/// Applies one `robust.FIELD=VALUE` or `naive.FIELD=VALUE` override. Returns "" or the error.
std::string applyControllerSetting(const std::string& setting, ControllerConfigs* out);

/// Both validate() results, prefixed with robust./naive.; "" when both are valid.
std::string validateControllerConfigs(const ControllerConfigs& c);

/// The settings that differ from the defaults, as `robust.f=v` lines (for the report).
std::string describeNonDefault(const ControllerConfigs& c);

}  // namespace bench
}  // namespace robust_grasp_primitive
