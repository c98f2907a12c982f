#include "controller_config.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "robust_grasp_primitive/core/controller_params.def.h"

namespace robust_grasp_primitive {
namespace bench {
namespace {

double parseDouble(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  double v = 0.0;
  in >> v;
  if (!in || !(in >> std::ws).eof()) throw std::invalid_argument(key + ": must be a number");
  if (!std::isfinite(v)) throw std::invalid_argument(key + ": must be finite");
  return v;
}

int parseInt(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  long v = 0;
  in >> v;
  if (!in || !(in >> std::ws).eof() || v < -1000000 || v > 1000000)
    throw std::invalid_argument(key + ": must be an integer");
  return static_cast<int>(v);
}

bool parseBool(const std::string& text, const std::string& key) {
  if (text == "true" || text == "True" || text == "1") return true;
  if (text == "false" || text == "False" || text == "0") return false;
  throw std::invalid_argument(key + ": must be true or false");
}

// Sets one field by name from its text; false when the name is not a field.
bool setRobust(RobustConfig* c, const std::string& f, const std::string& v,
               const std::string& key) {
#define RGP_SET_D(name)                   \
  if (f == #name) {                       \
    c->name = parseDouble(v, key);        \
    return true;                          \
  }
#define RGP_SET_I(name)                   \
  if (f == #name) {                       \
    c->name = parseInt(v, key);           \
    return true;                          \
  }
#define RGP_SET_B(name)                   \
  if (f == #name) {                       \
    c->name = parseBool(v, key);          \
    return true;                          \
  }
  RGP_ROBUST_DOUBLE_PARAMS(RGP_SET_D)
  RGP_ROBUST_INT_PARAMS(RGP_SET_I)
  RGP_ROBUST_BOOL_PARAMS(RGP_SET_B)
  return false;
}

bool setNaive(NaiveConfig* c, const std::string& f, const std::string& v, const std::string& key) {
  RGP_NAIVE_DOUBLE_PARAMS(RGP_SET_D)
  return false;
#undef RGP_SET_D
#undef RGP_SET_I
#undef RGP_SET_B
}

const char* const kServerKeys[] = {"world_frame",  "palm_frame",      "wrist_ft_frame",
                                   "feedback_rate_hz", "wrist_timeout_s", "lockstep_answer",
                                   "hand_rate_hz", "tactile_rate_hz", "stream_wait_periods",
                                   "lockstep_period_s"};

void loadSection(const YAML::Node& map, const std::string& section, ControllerConfigs* c) {
  if (!map.IsMap()) throw std::invalid_argument(section + ": must be a map of config fields");
  for (const auto& kv : map) {
    const std::string field = kv.first.as<std::string>();
    const std::string key = section + "." + field;
    if (!kv.second.IsScalar()) throw std::invalid_argument(key + ": must be a scalar");
    const std::string value = kv.second.Scalar();
    const bool known = section == "robust" ? setRobust(&c->robust, field, value, key)
                                           : setNaive(&c->naive, field, value, key);
    if (!known) throw std::invalid_argument(key + ": unknown field");
  }
}

}  // namespace

std::string loadControllerConfigYaml(const std::string& yaml_text, ControllerConfigs* out) {
  ControllerConfigs c = *out;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (root.IsNull()) {
      *out = c;
      return "";
    }
    if (!root.IsMap()) return "controller config: the document must be a map";
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key == "robust" || key == "naive") {
        loadSection(kv.second, key, &c);
        continue;
      }
      bool server = false;
      for (const char* s : kServerKeys) server = server || key == s;
      if (!server) return key + ": unknown key (expected robust, naive or a node parameter)";
    }
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const YAML::Exception& e) {
    return std::string("controller config: YAML error: ") + e.what();
  }
  *out = c;
  return "";
}

std::string loadControllerConfigFile(const std::string& path, ControllerConfigs* out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  std::stringstream text;
  text << in.rdbuf();
  const std::string err = loadControllerConfigYaml(text.str(), out);
  return err.empty() ? "" : path + ": " + err;
}

std::string applyControllerSetting(const std::string& setting, ControllerConfigs* out) {
  const auto eq = setting.find('=');
  const auto dot = setting.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    return "--set " + setting + ": expected robust.FIELD=VALUE or naive.FIELD=VALUE";
  const std::string section = setting.substr(0, dot);
  const std::string field = setting.substr(dot + 1, eq - dot - 1);
  const std::string value = setting.substr(eq + 1);
  const std::string key = section + "." + field;
  ControllerConfigs c = *out;
  try {
    bool known = false;
    if (section == "robust")
      known = setRobust(&c.robust, field, value, key);
    else if (section == "naive")
      known = setNaive(&c.naive, field, value, key);
    else
      return "--set " + setting + ": section must be robust or naive";
    if (!known) return "--set " + key + ": unknown field";
  } catch (const std::invalid_argument& e) {
    return std::string("--set ") + e.what();
  }
  *out = c;
  return "";
}

std::string validateControllerConfigs(const ControllerConfigs& c) {
  const std::string r = c.robust.validate();
  if (!r.empty()) return "robust." + r;
  const std::string n = c.naive.validate();
  if (!n.empty()) return "naive." + n;
  return "";
}

std::string describeNonDefault(const ControllerConfigs& c) {
  const RobustConfig rd;
  const NaiveConfig nd;
  std::ostringstream o;
#define RGP_DIFF_R(name) \
  if (c.robust.name != rd.name) o << "robust." #name "=" << c.robust.name << "\n";
#define RGP_DIFF_N(name) \
  if (c.naive.name != nd.name) o << "naive." #name "=" << c.naive.name << "\n";
  RGP_ROBUST_DOUBLE_PARAMS(RGP_DIFF_R)
  RGP_ROBUST_INT_PARAMS(RGP_DIFF_R)
  o << std::boolalpha;
  RGP_ROBUST_BOOL_PARAMS(RGP_DIFF_R)
  RGP_NAIVE_DOUBLE_PARAMS(RGP_DIFF_N)
#undef RGP_DIFF_R
#undef RGP_DIFF_N
  return o.str();
}

}  // namespace bench
}  // namespace robust_grasp_primitive
