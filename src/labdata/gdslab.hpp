#pragma once
// GDSLAB exports (GDS Instruments): "key","value" header rows, a "Start of Repeated Data" row,
// a header row of named columns with units, then one row per reading; several stages in one
// file, told apart by "Stage Number". docs/analysis.md lists the columns used.
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "labdata/lab_csv.hpp"

namespace grainlab::labdata {

struct GdsOptions {
  int stage = -1;            ///< stage to read; -1: the last stage in the file
  bool raw = false;          ///< from Load Cell, Axial Displacement, Radial and Pore Pressure
  double h0 = analysis::nan, d0 = analysis::nan;  ///< [m]; NaN: the header's "Initial Height"/"Initial Diameter"
  analysis::Loading loading = analysis::Loading::Unknown;  ///< Unknown: from the volumetric strain
  double cu = analysis::nan, e0 = analysis::nan;
};

struct GdsRead : LabRead {
  std::map<std::string, std::string> header;  ///< the "key","value" block
  std::vector<int> stages;                    ///< stage numbers present, in file order
  int stage = 0;                              ///< the stage read
};

Expected<GdsRead> read_gdslab(const std::filesystem::path& path, const GdsOptions& o = {});
Expected<GdsRead> parse_gdslab(std::string_view text, const std::string& file_name, const GdsOptions& o = {});
/// True when the text looks like a GDSLAB export (a "Start of Repeated Data" row near the top).
bool looks_like_gdslab(std::string_view text);

}  // namespace grainlab::labdata
