#pragma once
// Index properties per grading: a CSV with a "cu" column and any of e0, e_max, e_min,
// dr_percent, optionally grouped by a "material" column (examples/lab/table1.csv: the study's
// Table 1).
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/curve.hpp"
#include "core/expected.hpp"

namespace grainlab::labdata {

struct IndexRow {
  std::size_t line = 0;
  std::string material;  ///< empty when the file has no material column
  double cu = analysis::nan, e0 = analysis::nan, e_max = analysis::nan, e_min = analysis::nan;
  double dr = analysis::nan;  ///< relative density as a fraction (the file gives %)
};

Expected<std::vector<IndexRow>> read_index_table(const std::filesystem::path& path);

}  // namespace grainlab::labdata
