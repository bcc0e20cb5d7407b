#include "io/provenance.hpp"

#include <ctime>
#include <unistd.h>

#include "core/version.hpp"

namespace grainlab::io {

nlohmann::json law_json(const dem::ContactLaw& law) {
  // The registry's own keys (those of a material table), so that a record reads like its input.
  nlohmann::json j = {{"law", dem::contact_law_name(law)}};
  for (const auto& [key, value] : dem::contact_law_params(law))
    std::visit([&, k = key](const auto& v) { j[k] = v; }, value);
  return j;
}

nlohmann::json numerics_json(const dem::World& w) {
  const auto& d = w.def();
  return {{"boundary", w.periodic() ? "periodic" : "walls"},
          {"time_step_s", w.time_step()},
          {"critical_time_step_s", w.critical_time_step()},
          {"time_step_safety", d.time_step_safety},
          {"damping", d.local_damping},  // the material key's name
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
