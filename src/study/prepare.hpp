#pragma once
// grainlab prepare's work as a library function (the CLI subcommand and the Python module both
// call it): a prepare configuration read with its checks (docs/specimens.md: [specimen],
// [grading], [material], [numerics], [preparation], [consolidation], [index]), and the specimen
// built at its state and saved into a result folder:
//
//   DIR/specimen.ckpt          the consolidated specimen (World checkpoint)
//   DIR/specimen.json          its facts, state, rest check, numerics and provenance
//   DIR/config.resolved.toml   the configuration as used
//   DIR/packing.txt            the spheres as "x y z r" (packing/text_packing.hpp)
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "packing/specimen.hpp"
#include "schema/specimen.hpp"
#include "study/specimen_state.hpp"

namespace grainlab::study {

/// A prepare configuration as read.
struct PrepareConfig {
  packing::SpecimenDef def;
  StateTarget state;               ///< e0 or relative_density (specimen.*)
  IndexSettings index;             ///< [index] (the study's reader)
  std::optional<double> lab_e_max, lab_e_min;
  double rest_check_inertial_times = 10;  ///< 0: no rest check
  std::string name;
  schema::SpecimenRecipe recipe;   ///< [specimen] (the study's reader)
};

/// Reads every key of a prepare configuration (overrides already applied) and checks unknown
/// keys; errors name the file, line and key. `config_path` locates a sieve file and names the
/// specimen by default; numerics.threads defaults to `default_threads`, at most `max_threads`.
Expected<PrepareConfig> read_prepare_config(config::Config& c, const std::filesystem::path& config_path,
                                            int default_threads, int max_threads);

/// The files prepare_and_save writes into its folder.
const std::vector<std::string>& prepare_files();

struct PreparedSpecimen {
  packing::Specimen specimen;
  nlohmann::json record;           ///< specimen.json as written
};

/// Builds the specimen (index void ratios from `cache` when a D_r target or index.compute needs
/// them), runs the rest check on a copy and writes prepare_files() into `dir`, which must exist
/// and hold none of them (core/output_dir.hpp's prepare_output_dir). `cfg` gives the resolved
/// configuration; `command_line` goes into the provenance. A specimen whose e0 is outside the
/// tolerance is saved and returned (its facts say so): the caller decides what that means.
Expected<PreparedSpecimen> prepare_and_save(const PrepareConfig& L, const config::Config& cfg,
                                            const std::filesystem::path& dir, const std::filesystem::path& cache,
                                            const std::string& command_line, const packing::Logger& log);

}  // namespace grainlab::study
