#pragma once
// grainlab::schema — what a test writes besides its history and summary: the [outputs] table of a
// study (grainlab triaxial sets it from --snapshots and --contacts), with the defaults here only.
//
//   snapshots = [0.0, 0.05, 0.10, 0.20]   ε_a of the ParaView snapshots (each in [0, 0.9])
//   contact_network = false               also write the contact force network
//   checkpoint_every_s = 60               wall-clock seconds between shear checkpoints (> 0)
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"

namespace grainlab::schema {

struct OutputsDef {
  std::vector<double> snapshot_strains{0.0, 0.05, 0.10, 0.20};
  bool contact_network = false;
  double checkpoint_every_s = 60;
};

/// Reads table `table` ("outputs"); errors name FILE:LINE, the key and the range.
Expected<OutputsDef> read_outputs(config::Config& c, const std::string& table);
/// The table's keys, every value written.
nlohmann::json outputs_json(const OutputsDef& o);

}  // namespace grainlab::schema
