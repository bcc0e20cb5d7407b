#pragma once
// Laboratory triaxial files: CSV/TSV with a column mapping (command line or a small TOML file),
// in reduced form (strain, q, p' or pore/cell pressure) or as raw readings (load, displacement,
// cell and pore pressure, volume change) with the usual area correction. docs/analysis.md.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/curve.hpp"
#include "core/expected.hpp"
#include "labdata/table.hpp"

namespace grainlab::labdata {

/// A test read from a file, with what the reader noticed (gaps, re-zeroing, defaults).
struct LabRead {
  analysis::TestCurve curve;
  std::vector<std::string> warnings;
  std::string format;  ///< "history", "csv", "gdslab"
};

/// Which column holds what (header names, matched case-insensitively, units in "(…)" optional).
struct ColumnMap {
  // Reduced data
  std::string eps_a;   ///< axial strain (required unless raw)
  std::string q;       ///< deviator stress (required unless raw)
  std::string p;       ///< mean effective stress p' (else formed from u and cell, or du and p0)
  std::string u;       ///< pore pressure (absolute; with cell gives σ3' = cell − u)
  std::string du;      ///< excess pore pressure
  std::string eps_v;   ///< volumetric strain (compression positive); absent: 0 (undrained)
  std::string cell;    ///< cell (radial total) pressure
  std::string e;       ///< void ratio (optional)
  // Raw readings (raw = true)
  bool raw = false;
  std::string load;    ///< axial load (deviator force on the specimen)
  std::string disp;    ///< axial displacement (shortening positive)
  std::string vol;     ///< specimen volume decrease (optional; absent: constant volume)
  double h0 = analysis::nan, d0 = analysis::nan;  ///< specimen height and diameter at the start of shear [m]
  bool zero_load = true;                          ///< subtract the load of the first reading
  // Units of the columns whose header names none (a unit in the header always wins, docs/analysis.md
  // "Units"); empty = the default (%, kPa, kN, mm, mm3). apply_mapping() checks them.
  std::string strain_unit, stress_unit, force_unit, length_unit, volume_unit;
  double p0 = analysis::nan;  ///< p'0 [Pa] (needed only with du and no p/u/cell)
  double e0 = analysis::nan;
  double cu = analysis::nan;
  analysis::Loading loading = analysis::Loading::Unknown;  ///< Unknown: from the volumetric strain
  char delimiter = 0;  ///< 0 = detect
};

/// Applies one "key=value" setting (keys as in docs/analysis.md: eps_a, q, p, u, du, eps_v, cell,
/// e, load, disp, vol, h0_mm, d0_mm, p0_kPa, e0, cu, loading, strain_unit, stress_unit,
/// force_unit, length_unit, volume_unit, raw, delimiter). Unknown keys are errors.
Expected<void> apply_mapping(ColumnMap& m, std::string_view key_eq_value);
/// Reads a TOML mapping file (flat keys as above, or in [columns]/[units]/[specimen] tables).
/// Unknown keys are errors naming file, line and key.
Expected<ColumnMap> read_mapping_file(const std::filesystem::path& path);
/// The same from TOML text in memory (file_name used in messages); the fuzz target calls this.
Expected<ColumnMap> parse_mapping_toml(std::string_view text, const std::string& file_name);

/// Reads a lab CSV/TSV with a mapping.
Expected<LabRead> read_lab_csv(const std::filesystem::path& path, const ColumnMap& map);
/// The same from text in memory (file_name used in messages); the fuzz target calls this.
Expected<LabRead> parse_lab_csv(std::string_view text, const std::string& file_name, const ColumnMap& map);

/// Raw readings → strains and stresses (SI). ε_a = (δ − δ0)/H0; ε_v = (ΔV − ΔV0)/V0;
/// A = A0·(1 − ε_v)/(1 − ε_a) (right cylinder deforming uniformly); q = (F − F0)/A;
/// σ3' = cell − u; p' = σ3' + q/3; Δu = u − u0.
struct RawReadings {
  std::vector<double> load, disp, cell, u, vol;  ///< N, m, Pa, Pa, m³ (vol may be empty)
  double h0 = analysis::nan, d0 = analysis::nan;
  bool zero_load = true;
};
Expected<analysis::TestCurve> curve_from_raw(const RawReadings& r);

/// Re-zeroes strains at the first reading: ε' = (ε − ε_0)/(1 − ε_0) (SPEC §7: zero = start of shear).
void rezero_strain(std::vector<double>& eps);

/// Checks that no row has more non-empty fields than the header (names file and line).
Expected<void> check_row_widths(const Table& t);

}  // namespace grainlab::labdata
