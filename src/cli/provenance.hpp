#pragma once
// What every result folder records about how it was made (the brief's "provenance"): the
// version, the build, the command line, and the numerical settings that change results.
#include <ctime>
#include <string>

#include <nlohmann/json.hpp>

#include "core/version.hpp"
#include "dem/world.hpp"

namespace grainlab::cli {

inline nlohmann::json law_json(const dem::ContactLaw& law) {
  return std::visit(
      [](const auto& l) -> nlohmann::json {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, dem::LinearSpringCoulomb>) {
          return {{"law", "linear"}, {"k_n_N_per_m", l.k_n}, {"k_s_N_per_m", l.k_s}, {"mu", l.mu},
                  {"damping_normal", l.damping_normal}, {"damping_shear", l.damping_shear},
                  {"dashpot_mode", l.dashpot_mode == dem::DashpotMode::Full ? "full" : "no_tension"}};
        }
      },
      law);
}

/// Numerical settings of a world that change its results.
inline nlohmann::json numerics_json(const dem::World& w) {
  const auto& d = w.def();
  return {{"time_step_s", w.time_step()},
          {"critical_time_step_s", w.critical_time_step()},
          {"time_step_safety", d.time_step_safety},
          {"local_damping", d.local_damping},
          {"density_scale", d.density_scale},
          {"mass_scaling", "uniform density scale only"},
          {"skin_m", w.skin()},
          {"threads", d.threads},
          {"deterministic", d.deterministic},
          {"particle_law", law_json(d.particle_law)},
          {"wall_law", law_json(d.wall_law)}};
}

inline nlohmann::json provenance_json(const std::string& command_line) {
  char buf[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"grainlab_version", version_string},
          {"git_revision", git_revision},
          {"build", build_flags},
          {"command", command_line},
          {"created_utc", buf}};
}

inline std::string joined_command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

}  // namespace grainlab::cli
