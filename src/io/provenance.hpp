#pragma once
// Provenance and numerical settings of a run as JSON, for summary.json and the result files of
// every grainlab command that writes results.
#include <string>

#include <nlohmann/json.hpp>

#include "dem/world.hpp"

namespace grainlab::io {

nlohmann::json law_json(const dem::ContactLaw& law);
/// Numerical settings of a world that change its results (Δt, damping, scaling, laws, threads).
nlohmann::json numerics_json(const dem::World& w);
/// Version, git revision, build flags, command line, UTC time and host name.
nlohmann::json provenance_json(const std::string& command_line);
/// Current UTC time as 2026-12-13T04:05:06Z.
std::string utc_now();

}  // namespace grainlab::io
