#pragma once
// Delimited text (CSV, TSV, semicolons) with line and column numbers kept for every cell, so a
// reader can say exactly where a file is wrong. Quotes ("a, b", "" for a quote), CRLF, a UTF-8
// BOM and blank lines are handled; lines starting with '#' before the header are comments.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::labdata {

struct Row {
  std::size_t line = 0;               ///< 1-based line number in the file
  std::vector<std::string> fields;    ///< cells, unquoted, surrounding blanks trimmed
};

/// Splits text into rows of fields. `delimiter` 0: detected from the first non-comment line
/// (tab, then semicolon, then comma). An unterminated quote is an error naming line and column.
/// Blanks and a CR between a closing quote and the next delimiter or line end are dropped, so a
/// CRLF file with quoted fields splits exactly as its LF twin. Binary data (a control byte other
/// than tab, LF and CR, e.g. NUL) and UTF-16 text are errors naming the byte; nothing of the
/// data is echoed.
Expected<std::vector<Row>> split_rows(std::string_view text, const std::string& file_name, char delimiter = 0,
                                      bool skip_comments = true);

/// Reads a whole file; the error names the file.
Expected<std::string> read_text(const std::filesystem::path& path);

/// A header row and the data rows below it.
struct Table {
  std::string file;                   ///< file name used in messages
  Row header;
  std::vector<Row> rows;
  /// Index of the column whose name equals `name` (case-insensitive, blanks trimmed) or, failing
  /// that, whose name without a trailing unit "(…)"/"[…]" equals it. None when absent.
  std::optional<std::size_t> find(std::string_view name) const;
  /// Like find(), but an error names the file, the missing column and the columns there are.
  Expected<std::size_t> require(std::string_view name, std::string_view role) const;
};

/// Parses one numeric cell. Errors name file, line, column number and header name.
Expected<double> parse_number(const Table& t, const Row& r, std::size_t col);

/// The unit written in a column name: the text inside a trailing "(…)" or "[…]", or after the
/// last '_' (history.csv style, e.g. "sigma1_kPa"). Empty when there is none.
std::string unit_of(std::string_view column_name);

/// Factor from a unit to SI for a quantity kind, or an error naming the unit. Units match
/// case-insensitively ("kpa", "KPa" = kPa). Known: strain %, percent, pct, -, fraction, 1,
/// mm/mm, m/m; stress Pa, kPa, MPa, GPa, kN/m2, N/m2, bar, psi, ksi, kgf/cm2; force N, kN, lbf,
/// kgf; length mm, cm, m, um/µm, in; volume mm3, cm3, cc, ml, m3 (also ³ and ^3).
/// A unit of another quantity is an error that says so (e.g. "'kN' is a force unit").
enum class Quantity { Strain, Stress, Force, Length, Volume };
Expected<double> unit_factor(std::string_view unit, Quantity q);
/// The quantity a unit measures, if it is a known unit.
std::optional<Quantity> unit_quantity(std::string_view unit);
/// "strain", "stress", "force", "length", "volume".
const char* quantity_name(Quantity q);

/// How a column is read: its unit, the factor to SI, and a note for the reader's warnings when the
/// header's unit overrode a different unit from the mapping.
struct ColumnUnit {
  std::string unit;
  double factor = 1.0;
  std::string note;
};
/// The unit of column `col` for quantity `q`. The unit written in the header wins: a trailing
/// "(…)" or "[…]" must be a unit of `q`, else it is an error naming file, header line, column and
/// unit (a force unit for a stress column says that a stress needs an area, which only raw mode
/// has); a history-style suffix ("q_kPa") counts only when it is a unit of `q` ("eps_a" has
/// none). Then `given` (the mapping's `given_key`, e.g. stress_unit), then `dflt`.
Expected<ColumnUnit> column_unit(const Table& t, std::size_t col, Quantity q, std::string_view given,
                                 std::string_view given_key, std::string_view dflt);

/// Offset of the first byte that makes `text` binary (a control byte other than tab, LF, CR),
/// if any.
std::optional<std::size_t> find_binary(std::string_view text);
/// The text as it can be shown in a message: control characters, C1 controls and bytes that are
/// not UTF-8 become \xNN (or \u00NN); at most `max_bytes` bytes of input, then "…".
std::string printable(std::string_view s, std::size_t max_bytes = 60);

/// Numeric columns of a table with gaps reported: a row whose cell is empty in any requested
/// column is skipped and listed in `gaps` (file:line: which columns). A non-numeric cell is an error.
struct Columns {
  std::vector<std::vector<double>> values;  ///< values[k] for requested column k, one per kept row
  std::vector<std::size_t> lines;           ///< file line of each kept row
  std::vector<std::string> gaps;            ///< one message per skipped row
};
Expected<Columns> numeric_columns(const Table& t, const std::vector<std::size_t>& cols,
                                  const std::vector<const Row*>& rows);

std::string lower(std::string_view s);
std::string trim(std::string_view s);

}  // namespace grainlab::labdata
