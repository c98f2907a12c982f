// grasp_sim's command line. Hand-written rather than getopt_long: getopt permutes and keeps
// global state, and roslaunch's `__name:=` arguments must pass through untouched.
#include "robust_grasp_primitive/sim/sim_options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "robust_grasp_primitive/lcm/channels.h"
#include "robust_grasp_primitive/sim/sim_params.h"

namespace robust_grasp_primitive {
namespace sim {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// Whole-string strtod: "1.5x", " 2", "" are errors, not 1.5, 2 and 0.
bool parseDouble(const std::string& s, double* out) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// Digits only: strtoull would accept "-1" (as 2^64-1), leading blanks and "+".
bool parseU64(const std::string& s, uint64_t* out) {
  if (s.empty() || s.size() > 20) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (errno == ERANGE || *end != '\0') return false;
  *out = static_cast<uint64_t>(v);
  return true;
}

bool isRosArgument(const std::string& a) {
  return a.size() > 2 && a.compare(0, 2, "__") == 0 && a.find(":=") != std::string::npos;
}

}  // namespace

std::string parseSimOptions(const std::vector<std::string>& args, SimOptions* out) {
  // Parse into a copy so that a failed parse leaves *out as the caller had it.
  SimOptions o = *out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (isRosArgument(arg)) continue;
    if (arg == "--help" || arg == "-h") {
      // Help wins over anything after it, as users type it to find out what was wrong.
      o.help = true;
      *out = o;
      return "";
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      if (!arg.empty() && arg[0] == '-') return "unknown option '" + arg + "' (see --help)";
      return "unexpected argument '" + arg + "' (see --help)";
    }

    std::string name = arg;
    std::string value;
    bool has_inline_value = false;
    const std::size_t eq = arg.find('=');
    if (eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      has_inline_value = true;
    }

    // Flags.
    bool* flag = nullptr;
    bool flag_value = true;
    if (name == "--lockstep") {
      flag = &o.lockstep;
    } else if (name == "--no-noise") {
      flag = &o.noise;
      flag_value = false;
    } else if (name == "--no-weld") {
      flag = &o.weld;
      flag_value = false;
    } else if (name == "--verbose") {
      flag = &o.verbose;
    }
    if (flag != nullptr) {
      if (has_inline_value) return name + ": takes no value (got '" + value + "')";
      *flag = flag_value;
      continue;
    }

    const bool takes_value = name == "--object" || name == "--objects" || name == "--lcm-url" ||
                             name == "--rate" || name == "--lockstep-timeout" || name == "--seed" ||
                             name == "--lockstep-period" ||
                             name == "--duration" || name == "--faults" ||
                             name == "--pad-patch";
    if (!takes_value) return "unknown option '" + name + "' (see --help)";
    if (!has_inline_value) {
      // "--object --lockstep" is a forgotten value, not an object called "--lockstep".
      if (i + 1 >= args.size() || args[i + 1].compare(0, 2, "--") == 0 ||
          isRosArgument(args[i + 1])) {
        return name + ": missing value";
      }
      value = args[++i];
    }

    if (name == "--object") {
      if (value.empty()) return "--object: expected an object name, got ''";
      o.object = value;
    } else if (name == "--objects") {
      if (value.empty()) return "--objects: expected a YAML file path, got ''";
      o.objects_file = value;
    } else if (name == "--lcm-url") {
      // Only the shape is checked here; LCM itself reports an unknown provider when opening.
      const std::size_t sep = value.find("://");
      if (sep == std::string::npos || sep == 0) {
        return "--lcm-url: expected PROVIDER://ADDRESS (e.g. " +
               std::string(lcm_io::kDefaultLcmUrl) + " or memq://), got '" + value + "'";
      }
      o.lcm_url = value;
    } else if (name == "--rate") {
      double factor = 0.0;
      if (value == "realtime") {
        o.rate_mode = SimOptions::RateMode::kRealtime;
        o.rate_factor = 1.0;
      } else if (value == "max") {
        o.rate_mode = SimOptions::RateMode::kMax;
      } else if (parseDouble(value, &factor) && factor > 0.0) {
        o.rate_mode = SimOptions::RateMode::kFactor;
        o.rate_factor = factor;
      } else {
        return "--rate: expected realtime, max or a positive factor, got '" + value + "'";
      }
    } else if (name == "--lockstep-timeout") {
      double t = 0.0;
      if (!parseDouble(value, &t) || !(t > 0.0)) {
        return "--lockstep-timeout: expected a positive number of seconds, got '" + value + "'";
      }
      o.lockstep_timeout_s = t;
    } else if (name == "--lockstep-period") {
      double t = 0.0;
      if (!parseDouble(value, &t) || !(t > 0.0)) {
        return "--lockstep-period: expected a positive number of seconds, got '" + value + "'";
      }
      o.lockstep_period_s = t;
    } else if (name == "--seed") {
      uint64_t seed = 0;
      if (!parseU64(value, &seed)) {
        return "--seed: expected an unsigned 64-bit integer, got '" + value + "'";
      }
      o.seed = seed;
    } else if (name == "--duration") {
      double d = 0.0;
      if (!parseDouble(value, &d) || d < 0.0) {
        return "--duration: expected simulated seconds >= 0 (0 = run until killed), got '" + value +
               "'";
      }
      o.duration_s = d;
    } else if (name == "--faults") {
      const std::string err = parseFaultSpec(value, &o.faults);
      if (!err.empty()) return "--faults: " + err;
    } else if (name == "--pad-patch") {
      double a = 0.0;
      if (!parseDouble(value, &a) || !(a >= 0.0 && a <= 0.05)) {
        return "--pad-patch: expected a contact patch radius in [0, 0.05] m, got '" + value + "'";
      }
      o.pad_patch_m = a;
    }
  }
  *out = o;
  return "";
}

std::string simUsage() {
  // Defaults and rates come from the structs themselves so the text cannot drift from them.
  const SimOptions d;
  const SensorParams s;
  using namespace lcm_io;  // NOLINT(build/namespaces): channel constants only, in a .cpp
  std::ostringstream u;
  u << "Usage: grasp_sim [options]\n"
       "ODE simulator of a three-finger hand, wrist F/T sensor and table-top objects; speaks\n"
       "LCM only (no ROS master needed).\n"
       "\n"
       "Options (--opt VALUE and --opt=VALUE are both accepted):\n"
       "  --object NAME            object placed on the table at start (default "
    << d.object
    << ")\n"
       "                           built-in: box1..box4, cylinder1..cylinder4, other1, other2\n"
       "  --objects FILE           YAML user catalogue added to the built-in one (default: "
       "none)\n"
       "  --lcm-url URL            LCM provider (default "
    << d.lcm_url
    << ")\n"
       "  --rate MODE              realtime, max (as fast as possible) or FACTOR, a positive\n"
       "                           number of simulated seconds per wall second (default "
       "realtime)\n"
       "  --lockstep               after each HAND_STATE (every "
    << num(d.lockstep_period_s * 1000.0)
    << " ms sim time) wait for a\n"
       "                           HAND_COMMAND/WRIST_COMMAND answering it (default off)\n"
       "  --lockstep-period SEC    sim time between lockstep waits (default "
    << num(d.lockstep_period_s)
    << " s); shorter than\n"
       "                           the HAND_STATE period: wait on every k-th step's state\n"
       "                           (0.001 = every step, as the in-process bench)\n"
       "  --lockstep-timeout SEC   wall time to wait for that command before going on\n"
       "                           (default "
    << num(d.lockstep_timeout_s)
    << " s)\n"
       "  --seed N                 unsigned 64-bit seed of sensor noise and bias (default "
    << d.seed
    << ")\n"
       "  --duration SEC           simulated seconds to run, then exit; 0 = until killed\n"
       "                           (default "
    << num(d.duration_s)
    << ")\n"
       "  --no-noise               turn sensor noise, bias and quantisation off (default on)\n"
       "  --no-weld                never weld a still hand (PhysicsParams::weld_still_hand,\n"
       "                           docs/sim_parameters.md; default: weld)\n"
       "  --pad-patch M            one contact per distal pad and object, with the spinning\n"
       "                           friction of a patch of radius M m (PhysicsParams::\n"
       "                           pad_patch_radius_m; default 0.005; 0: the flat pad's\n"
       "                           own contacts)\n"
       "  --verbose                print a status line per simulated second\n"
       "  --faults SPEC            inject sensor faults into the published streams (default\n"
       "                           none); seeded by --seed:\n"
    << faultSpecHelp("                           ")
    << "  --help, -h               print this text and exit\n"
       "  Arguments __NAME:=VALUE (roslaunch's __name:=, __log:=) are ignored.\n"
       "\n"
       "Published LCM channels (rates in simulated time):\n"
       "  "
    << kChannelWristFt << "      wrist 6-axis wrench, sensor frame, " << num(s.wrist_rate_hz)
    << " Hz\n"
       "  "
    << kChannelHandState << "    joint angles, velocities, strain gauges, breakaway, "
    << num(s.hand_rate_hz)
    << " Hz\n"
       "  "
    << kChannelTactile << "       fingertip pressure grids, " << num(s.tactile_rate_hz)
    << " Hz\n"
       "  "
    << kChannelSimState << "     ground truth (evaluation only), " << num(s.sim_state_rate_hz)
    << " Hz\n"
       "Subscribed LCM channels:\n"
       "  "
    << kChannelHandCommand
    << "  finger and spread targets\n"
       "  "
    << kChannelWristCommand
    << " target palm pose or twist\n"
       "  "
    << kChannelSimCommand
    << "   reset (object, pose), pause, step\n"
       "\n"
       "udpm:// needs a multicast route; on a host without one (LCM's self-test fails), as "
       "root:\n"
       "  ip route add 224.0.0.0/4 dev lo\n"
       "memq:// works in-process only; ttl=0 keeps traffic on this host.\n";
  return u.str();
}

SimParams withOptions(SimParams params, const SimOptions& options) {
  params.sensors.noise = options.noise;
  params.physics.weld_still_hand = options.weld;
  params.physics.pad_patch_radius_m = options.pad_patch_m;
  return params;
}

}  // namespace sim
}  // namespace robust_grasp_primitive
