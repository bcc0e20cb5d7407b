#include "labdata/table.hpp"

#include "core/text.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace grainlab::labdata {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

Expected<std::string> read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("{}: cannot open the file", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

static char detect_delimiter(std::string_view line) {
  bool q = false;
  std::size_t tabs = 0, semis = 0, commas = 0;
  for (char c : line) {
    if (c == '"') q = !q;
    if (q) continue;
    tabs += c == '\t';
    semis += c == ';';
    commas += c == ',';
  }
  if (tabs > 0) return '\t';
  if (semis > commas) return ';';
  return ',';
}

std::optional<std::size_t> find_binary(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return i;
  }
  return std::nullopt;
}

std::string printable(std::string_view s, std::size_t max_bytes) { return grainlab::printable(s, max_bytes); }

Expected<std::vector<Row>> split_rows(std::string_view text, const std::string& file, char delim, bool skip_comments) {
  if (text.size() >= 2 &&
      ((static_cast<unsigned char>(text[0]) == 0xFF && static_cast<unsigned char>(text[1]) == 0xFE) ||
       (static_cast<unsigned char>(text[0]) == 0xFE && static_cast<unsigned char>(text[1]) == 0xFF)))
    return make_error(
        "{}: UTF-16 text (byte-order mark at byte 1): expected UTF-8 or ASCII text; save the file as "
        "UTF-8 (or \"CSV UTF-8\")",
        file);
  if (auto b = find_binary(text))
    return make_error("{}: binary data at byte {} (0x{:02X}): expected delimited text (CSV/TSV)", file, *b + 1,
                      static_cast<unsigned char>(text[*b]));
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);
  std::vector<Row> rows;
  std::size_t pos = 0, line = 1;
  bool seen_data = false;
  while (pos < text.size()) {
    const std::size_t line_start = pos;
    const std::size_t start_line = line;
    // Find the logical end of the row (newlines inside quotes belong to the field).
    if (!seen_data && skip_comments && text[pos] == '#') {
      while (pos < text.size() && text[pos] != '\n') ++pos;
      ++pos, ++line;
      continue;
    }
    if (delim == 0) {
      std::size_t e = text.find('\n', pos);
      delim = detect_delimiter(text.substr(pos, e == std::string_view::npos ? std::string_view::npos : e - pos));
    }
    Row r;
    r.line = start_line;
    std::string field;
    bool quoted = false, was_quoted = false, after_quote = false;
    std::size_t quote_line = 0, quote_col = 0;
    bool end_of_row = false;
    while (!end_of_row) {
      if (pos >= text.size()) {
        if (quoted)
          return make_error("{}:{}:{}: unterminated quoted field (the closing '\"' is missing)", file, quote_line,
                            quote_col);
        end_of_row = true;
        break;
      }
      const char c = text[pos];
      if (quoted) {
        if (c == '"') {
          if (pos + 1 < text.size() && text[pos + 1] == '"') {
            field += '"';
            pos += 2;
            continue;
          }
          quoted = false;
          after_quote = true;
          ++pos;
          continue;
        }
        if (c == '\n') ++line;
        field += c;
        ++pos;
        continue;
      }
      if (c == '"' && trim(field).empty()) {
        quoted = was_quoted = true;
        quote_line = line;
        quote_col = pos - line_start + 1;
        field.clear();
        ++pos;
        continue;
      }
      if (c == delim) {
        r.fields.push_back(was_quoted ? field : trim(field));
        field.clear();
        was_quoted = after_quote = false;
        ++pos;
        continue;
      }
      if (c == '\n') {
        ++pos;
        ++line;
        end_of_row = true;
        break;
      }
      // Between a closing quote and the delimiter: blanks and the CR of a CRLF are not data.
      if (after_quote && (c == ' ' || c == '\t' || c == '\r')) {
        ++pos;
        continue;
      }
      field += c;
      ++pos;
    }
    r.fields.push_back(was_quoted ? field : trim(field));
    bool blank = true;
    for (const auto& f : r.fields) blank = blank && f.empty();
    if (blank) continue;
    seen_data = true;
    rows.push_back(std::move(r));
  }
  return rows;
}

static std::string strip_unit(std::string_view name) {
  std::string n = trim(name);
  if (!n.empty() && (n.back() == ')' || n.back() == ']')) {
    const char open = n.back() == ')' ? '(' : '[';
    const std::size_t k = n.rfind(open);
    if (k != std::string::npos) return trim(std::string_view(n).substr(0, k));
  }
  return n;
}

std::optional<std::size_t> Table::find(std::string_view name) const {
  const std::string want = lower(trim(name));
  for (std::size_t i = 0; i < header.fields.size(); ++i)
    if (lower(header.fields[i]) == want) return i;
  for (std::size_t i = 0; i < header.fields.size(); ++i)
    if (lower(strip_unit(header.fields[i])) == want) return i;
  return std::nullopt;
}

Expected<std::size_t> Table::require(std::string_view name, std::string_view role) const {
  if (auto i = find(name)) return *i;
  std::string have;
  for (const auto& f : header.fields) have += (have.empty() ? "'" : ", '") + printable(f) + "'";
  return make_error("{}:{}: missing column '{}' ({}); the header has: {}", file, header.line, printable(name), role,
                    have);
}

Expected<double> parse_number(const Table& t, const Row& r, std::size_t col) {
  const std::string s = trim(r.fields[col]);  // a quoted cell keeps its blanks: " 12.5" is 12.5
  const std::string colname = col < t.header.fields.size() ? printable(t.header.fields[col]) : std::string("?");
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || !std::isfinite(v))
    return make_error("{}:{}: column {} ('{}'): expected a finite number, got '{}'", t.file, r.line, col + 1, colname,
                      printable(s, 40));
  return v;
}

std::string unit_of(std::string_view column_name) {
  std::string n = trim(column_name);
  if (!n.empty() && (n.back() == ')' || n.back() == ']')) {
    const char open = n.back() == ')' ? '(' : '[';
    const std::size_t k = n.rfind(open);
    if (k != std::string::npos) return trim(std::string_view(n).substr(k + 1, n.size() - k - 2));
  }
  const std::size_t u = n.rfind('_');
  if (u != std::string::npos && u + 1 < n.size()) return n.substr(u + 1);
  return {};
}

namespace {

struct UnitSpelling {
  const char* name;  ///< matched case-insensitively
  Quantity q;
  double factor;  ///< to SI (fraction, Pa, N, m, m³)
};

constexpr double kPsi = 4.4482216152605 / (0.0254 * 0.0254);  // lbf/in² [Pa]
// clang-format off
constexpr UnitSpelling kUnits[] = {
    {"%", Quantity::Strain, 0.01},         {"percent", Quantity::Strain, 0.01},    {"pct", Quantity::Strain, 0.01},
    {"-", Quantity::Strain, 1.0},          {"fraction", Quantity::Strain, 1.0},    {"1", Quantity::Strain, 1.0},
    {"mm/mm", Quantity::Strain, 1.0},      {"m/m", Quantity::Strain, 1.0},
    {"Pa", Quantity::Stress, 1.0},         {"kPa", Quantity::Stress, 1e3},         {"MPa", Quantity::Stress, 1e6},
    {"GPa", Quantity::Stress, 1e9},        {"N/m2", Quantity::Stress, 1.0},        {"N/m²", Quantity::Stress, 1.0},
    {"N/m^2", Quantity::Stress, 1.0},      {"kN/m2", Quantity::Stress, 1e3},       {"kN/m²", Quantity::Stress, 1e3},
    {"kN/m^2", Quantity::Stress, 1e3},     {"bar", Quantity::Stress, 1e5},         {"psi", Quantity::Stress, kPsi},
    {"ksi", Quantity::Stress, 1e3 * kPsi}, {"kgf/cm2", Quantity::Stress, 98066.5},
    {"kgf/cm²", Quantity::Stress, 98066.5}, {"kgf/cm^2", Quantity::Stress, 98066.5},
    {"N", Quantity::Force, 1.0},           {"kN", Quantity::Force, 1e3},           {"kgf", Quantity::Force, 9.80665},
    {"lbf", Quantity::Force, 4.4482216152605},
    {"mm", Quantity::Length, 1e-3},        {"cm", Quantity::Length, 1e-2},         {"m", Quantity::Length, 1.0},
    {"um", Quantity::Length, 1e-6},        {"µm", Quantity::Length, 1e-6},         {"in", Quantity::Length, 0.0254},
    {"mm3", Quantity::Volume, 1e-9},       {"mm³", Quantity::Volume, 1e-9},        {"mm^3", Quantity::Volume, 1e-9},
    {"cm3", Quantity::Volume, 1e-6},       {"cm³", Quantity::Volume, 1e-6},        {"cm^3", Quantity::Volume, 1e-6},
    {"cc", Quantity::Volume, 1e-6},        {"ml", Quantity::Volume, 1e-6},         {"m3", Quantity::Volume, 1.0},
    {"m³", Quantity::Volume, 1.0},         {"m^3", Quantity::Volume, 1.0},
};
// clang-format on

const char* unit_list(Quantity q) {
  switch (q) {
    case Quantity::Strain: return "%, fraction, -";
    case Quantity::Stress: return "Pa, kPa, MPa, kN/m2, bar, psi, ksi, kgf/cm2";
    case Quantity::Force: return "N, kN, lbf, kgf";
    case Quantity::Length: return "mm, cm, m, in";
    case Quantity::Volume: return "mm3, cm3, ml, m3";
  }
  return "";
}

const UnitSpelling* find_unit(std::string_view unit) {
  const std::string u = lower(trim(unit));
  for (const auto& k : kUnits)
    if (lower(k.name) == u) return &k;
  return nullptr;
}

// The text inside a trailing "(…)" or "[…]" of a column name, if there is one.
std::optional<std::string> bracketed_unit(std::string_view column_name) {
  std::string n = trim(column_name);
  if (!n.empty() && (n.back() == ')' || n.back() == ']')) {
    const char open = n.back() == ')' ? '(' : '[';
    const std::size_t k = n.rfind(open);
    if (k != std::string::npos) return trim(std::string_view(n).substr(k + 1, n.size() - k - 2));
  }
  return std::nullopt;
}

}  // namespace

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::Strain: return "strain";
    case Quantity::Stress: return "stress";
    case Quantity::Force: return "force";
    case Quantity::Length: return "length";
    case Quantity::Volume: return "volume";
  }
  return "";
}

std::optional<Quantity> unit_quantity(std::string_view unit) {
  if (const auto* k = find_unit(unit)) return k->q;
  return std::nullopt;
}

Expected<double> unit_factor(std::string_view unit, Quantity q) {
  const std::string u = printable(trim(unit), 40);
  const UnitSpelling* k = find_unit(unit);
  if (k && k->q == q) return k->factor;
  if (k && k->q == Quantity::Force && q == Quantity::Stress)
    return make_error(
        "'{}' is a force unit: a stress cannot be read from a force without the specimen's area, which "
        "only raw mode has (raw=true with load=COLUMN, h0_mm and d0_mm: q = F/A with the area "
        "correction); expected a stress unit ({})",
        u, unit_list(q));
  if (k)
    return make_error("'{}' is a {} unit; expected a {} unit ({})", u, quantity_name(k->q), quantity_name(q),
                      unit_list(q));
  return make_error("unknown unit '{}'; expected a {} unit ({})", u, quantity_name(q), unit_list(q));
}

Expected<ColumnUnit> column_unit(const Table& t, std::size_t col, Quantity q, std::string_view given,
                                 std::string_view given_key, std::string_view dflt) {
  const std::string& name = t.header.fields[col];
  auto fail = [&](const std::string& why) {
    return make_error("{}:{}: column {} ('{}'): {}", t.file, t.header.line, col + 1, printable(name), why);
  };
  ColumnUnit out;
  std::optional<std::string> header = bracketed_unit(name);
  if (!header) {
    // history.csv style ("q_kPa"); "eps_a" has no unit, so only a unit of this quantity counts.
    const std::size_t us = name.rfind('_');
    if (us != std::string::npos && us + 1 < name.size()) {
      const std::string suffix = name.substr(us + 1);
      if (const auto* k = find_unit(suffix); k && k->q == q) header = suffix;
    }
  }
  if (header) {
    auto f = unit_factor(*header, q);
    if (!f) return fail(f.error().message);
    out.unit = *header;
    out.factor = *f;
    if (!trim(given).empty()) {
      auto g = unit_factor(given, q);
      if (g && *g != *f)
        out.note = fmt::format("{}:{}: column {} ('{}') read in {} as its header says, not in the mapping's {} = {}",
                               t.file, t.header.line, col + 1, printable(name), printable(*header, 40), given_key,
                               printable(given, 40));
    }
    return out;
  }
  const std::string_view u = trim(given).empty() ? dflt : given;
  auto f = unit_factor(u, q);
  if (!f) {
    if (trim(given).empty()) return fail(f.error().message);
    return fail(fmt::format("{} = {}: {}", given_key, printable(given, 40), f.error().message));
  }
  out.unit = std::string(u);
  out.factor = *f;
  return out;
}

Expected<Columns> numeric_columns(const Table& t, const std::vector<std::size_t>& cols,
                                  const std::vector<const Row*>& rows) {
  Columns out;
  out.values.resize(cols.size());
  for (const Row* r : rows) {
    std::string missing;
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const std::size_t c = cols[k];
      if (c >= r->fields.size() || trim(r->fields[c]).empty())
        missing += (missing.empty() ? "'" : ", '") + printable(t.header.fields[c]) + "' (column " +
                   std::to_string(c + 1) + ")";
    }
    if (!missing.empty()) {
      out.gaps.push_back(fmt::format("{}:{}: empty {}: row skipped", t.file, r->line, missing));
      continue;
    }
    for (std::size_t k = 0; k < cols.size(); ++k) {
      auto v = parse_number(t, *r, cols[k]);
      if (!v) return v.error();
      out.values[k].push_back(*v);
    }
    out.lines.push_back(r->line);
  }
  return out;
}

}  // namespace grainlab::labdata
