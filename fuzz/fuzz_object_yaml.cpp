// Fuzz target: the user object catalogue loader (ObjectCatalog::loadYamlString, the parser
// behind grasp_sim / grasp_bench --objects FILE.yaml). Input: the YAML text.
// Properties:
//  - only ConfigError escapes (anything else, e.g. a YAML::Exception or std::out_of_range,
//    reaches libFuzzer as an uncaught exception and counts as a crash);
//  - its message names the source ("fuzz.yaml: ...");
//  - a rejected file adds nothing; an accepted one adds only objects that validateObjectSpec()
//    accepts, with names new to the catalogue and unique.
#include <cstdint>
#include <set>
#include <string>

#include "fuzz_input.h"
#include "robust_grasp_primitive/sim/object_catalog.h"

namespace rgs = robust_grasp_primitive::sim;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const rgs::ObjectCatalog kBuiltin = rgs::ObjectCatalog::builtin();
  const std::string text(reinterpret_cast<const char*>(data), size);
  rgs::ObjectCatalog catalog = kBuiltin;
  const std::size_t before = catalog.objects().size();
  try {
    catalog.loadYamlString(text, "fuzz.yaml");
  } catch (const rgs::ConfigError& e) {
    const std::string what = e.what();
    RGP_FUZZ_CHECK(what.rfind("fuzz.yaml", 0) == 0, "error does not name the file: " + what);
    RGP_FUZZ_CHECK(what.size() > std::string("fuzz.yaml: ").size(), "empty error: " + what);
    RGP_FUZZ_CHECK(catalog.objects().size() == before, "a rejected file added objects: " + what);
    return 0;
  }
  std::set<std::string> names;
  for (const rgs::ObjectSpec& o : catalog.objects()) {
    RGP_FUZZ_CHECK(names.insert(o.name).second, "duplicate object name '" + o.name + "'");
  }
  for (std::size_t i = before; i < catalog.objects().size(); ++i) {
    const rgs::ObjectSpec& o = catalog.objects()[i];
    const std::string why = rgs::validateObjectSpec(o);
    RGP_FUZZ_CHECK(why.empty(), "accepted an invalid object '" + o.name + "': " + why);
    RGP_FUZZ_CHECK(!o.name.empty(), "accepted an object without a name");
    RGP_FUZZ_CHECK(catalog.find(o.name) == &o, "find() does not return the loaded object");
  }
  return 0;
}
