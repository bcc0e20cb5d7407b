#include "labdata/table.hpp"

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

namespace {

// Length of the valid UTF-8 sequence at s[i], 0 if the bytes there are not UTF-8.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // range of the first continuation byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no UTF-16 surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;  // no overlong forms
    if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

}  // namespace

std::string printable(std::string_view s, std::size_t max_bytes) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    if (i >= max_bytes) {
      out += "…";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = utf8_length(s, i);
    if (n == 1 && c >= 0x20 && c != 0x7F) {
      out += static_cast<char>(c);
    } else if (n == 1 || n == 0) {
      out += c == '\t' ? std::string("\\t") : fmt::format("\\x{:02X}", c);
    } else if (n == 2 && c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned char>(s[i + 1]));  // C1 control (e.g. CSI)
    } else {
      out.append(s.substr(i, n));
    }
    i += n == 0 ? 1 : n;
  }
  return out;
}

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

Expected<double> unit_factor(std::string_view unit, Quantity q) {
  const std::string u = trim(unit);
  switch (q) {
    case Quantity::Strain:
      if (u == "%" || u == "percent") return 0.01;
      if (u == "-" || u == "" || u == "fraction" || u == "1") return 1.0;
      break;
    case Quantity::Stress:
      if (u == "kPa") return 1e3;
      if (u == "Pa") return 1.0;
      if (u == "MPa") return 1e6;
      break;
    case Quantity::Force:
      if (u == "N") return 1.0;
      if (u == "kN") return 1e3;
      break;
    case Quantity::Length:
      if (u == "mm") return 1e-3;
      if (u == "m") return 1.0;
      if (u == "cm") return 1e-2;
      break;
    case Quantity::Volume:
      if (u == "mm3" || u == "mm³" || u == "mm^3") return 1e-9;
      if (u == "cm3" || u == "cm³" || u == "cc" || u == "ml" || u == "mL") return 1e-6;
      if (u == "m3" || u == "m³") return 1.0;
      break;
  }
  static const char* kinds[] = {"strain (%, fraction)", "stress (Pa, kPa, MPa)", "force (N, kN)",
                                "length (mm, cm, m)", "volume (mm3, cm3, m3)"};
  return make_error("unknown unit '{}' for {}", u, kinds[static_cast<int>(q)]);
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
