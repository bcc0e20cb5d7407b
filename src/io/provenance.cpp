#include "io/provenance.hpp"

#include <ctime>
#include <unistd.h>

#include "core/version.hpp"

namespace grainlab::io {

nlohmann::json law_json(const dem::ContactLaw& law) {
  return std::visit(
      [](const auto& l) -> nlohmann::json {
        return {{"law", "linear"}, {"k_n_N_per_m", l.k_n}, {"k_s_N_per_m", l.k_s}, {"mu", l.mu},
                {"damping_normal", l.damping_normal}, {"damping_shear", l.damping_shear},
                {"dashpot_mode", l.dashpot_mode == dem::DashpotMode::Full ? "full" : "no_tension"}};
      },
      law);
}

nlohmann::json numerics_json(const dem::World& w) {
  const auto& d = w.def();
  return {{"time_step_s", w.time_step()},
          {"critical_time_step_s", w.critical_time_step()},
          {"time_step_safety", d.time_step_safety},
          {"local_damping", d.local_damping},
          {"density_scale", d.density_scale},
          {"skin_m", w.skin()},
          {"threads", d.threads},
          {"deterministic", d.deterministic},
          {"particle_law", law_json(d.particle_law)},
          {"wall_law", law_json(d.wall_law)}};
}

std::string utc_now() {
  char buf[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

nlohmann::json provenance_json(const std::string& command_line) {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return {{"version", version_string}, {"git_revision", git_revision}, {"build_flags", build_flags},
          {"command", command_line},   {"started_utc", utc_now()},     {"host", host}};
}

}  // namespace grainlab::io
