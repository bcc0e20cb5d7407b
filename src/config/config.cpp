#include "config/config.hpp"
#include "core/text.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

namespace grainlab::config {

namespace {

std::vector<std::string> split_key(std::string_view key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.emplace_back(key.substr(start, dot == std::string_view::npos ? key.npos : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool valid_key(std::string_view key) {
  if (key.empty()) return false;
  for (const auto& p : split_key(key))
    if (p.empty()) return false;
  return true;
}

std::string fmt_num(double v) { return fmt::format("{}", v); }

std::string printable(std::string_view s) { return grainlab::printable(s, 80); }

// The first byte of `text` that cannot be in a TOML file: a control byte other than tab, LF and
// CR, or a byte that is not part of valid UTF-8.
std::optional<std::size_t> find_binary(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return i;
    const std::size_t n = utf8_length(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::nullopt;
}

std::string type_phrase(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return fmt::format("a string \"{}\"", printable(*n.value<std::string>()));
    case toml::node_type::integer: return fmt::format("{}", *n.value<std::int64_t>());
    case toml::node_type::floating_point: return fmt_num(*n.value<double>());
    case toml::node_type::boolean: return *n.value<bool>() ? "true" : "false";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// Copies a node (any type) into `table[key]`.
void assign_node(toml::table& table, const std::string& key, const toml::node& n) {
  n.visit([&](const auto& v) { table.insert_or_assign(key, v); });
}

void collect_leaves(const toml::table& t, const std::string& prefix,
                    std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table(); sub && !sub->empty())
      collect_leaves(*sub, path, out);
    else
      out.emplace_back(path, &v);
  }
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (bounded_lo && (lo_open ? !(v > lo) : !(v >= lo))) return false;
  if (bounded_hi && (hi_open ? !(v < hi) : !(v <= hi))) return false;
  return true;
}

std::string Range::describe() const {
  if (bounded_lo && bounded_hi)
    return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", fmt_num(lo), fmt_num(hi), hi_open ? ")" : "]");
  if (bounded_lo) return fmt::format("{} {}", lo_open ? ">" : "≥", fmt_num(lo));
  if (bounded_hi) return fmt::format("{} {}", hi_open ? "<" : "≤", fmt_num(hi));
  return "";
}

struct Config::Impl {
  std::string source;
  toml::table root;
  std::map<std::string, std::string> override_origin;  // dotted key → "--set k=v"
  std::set<std::string> used;
  std::set<std::string> defaulted;

  const toml::node* find(std::string_view key) const {
    const toml::node* n = &root;
    for (const auto& p : split_key(key)) {
      const auto* t = n->as_table();
      if (!t) return nullptr;
      n = t->get(p);
      if (!n) return nullptr;
    }
    return n;
  }

  // Table that holds the last component of `key`, created when missing. Replaces non-table
  // intermediate values.
  toml::table& parent_of(std::string_view key) {
    auto parts = split_key(key);
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      auto* n = t->get(parts[i]);
      if (!n || !n->is_table()) {
        t->insert_or_assign(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      t = n->as_table();
    }
    return *t;
  }

  std::string where(std::string_view key) const {
    // The override of this key or of a table above it wins.
    std::string k(key);
    while (true) {
      if (auto it = override_origin.find(k); it != override_origin.end()) return it->second;
      const auto dot = k.rfind('.');
      if (dot == std::string::npos) break;
      k.resize(dot);
    }
    if (defaulted.count(std::string(key))) return "default";
    const toml::node* n = find(key);
    if (n && n->source().begin.line > 0) return fmt::format("{}:{}", source, n->source().begin.line);
    return source;
  }

  bool is_used(const std::string& key) const {
    std::string k = key;
    while (true) {
      if (used.count(k)) return true;
      const auto dot = k.rfind('.');
      if (dot == std::string::npos) return false;
      k.resize(dot);
    }
  }

  template <class T>
  void record_default(std::string_view key, const T& v) {
    used.insert(std::string(key));
    defaulted.insert(std::string(key));
    parent_of(key).insert_or_assign(split_key(key).back(), v);
  }

  Error bad(std::string_view key, const std::string& expected, const toml::node& n) const {
    return make_error("{}: {}: expected {}, got {}", where(key), key, expected, type_phrase(n));
  }
};

Config::Config() : impl_(std::make_unique<Impl>()) {}
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::Config(const Config& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
Config& Config::operator=(const Config& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}

Expected<Config> Config::parse(std::string_view text, std::string source_name) {
  Config c;
  c.impl_->source = std::move(source_name);
  if (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")
    return make_error("{}: UTF-16 text (byte-order mark at byte 1): expected a TOML file in UTF-8; save it as UTF-8",
                      c.impl_->source);
  if (auto b = find_binary(text))
    return make_error("{}: binary data at byte {} (0x{:02X}, line {}): expected a TOML text file (UTF-8)",
                      c.impl_->source, *b + 1, static_cast<unsigned char>(text[*b]),
                      1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(*b), '\n'));
  try {
    c.impl_->root = toml::parse(text, c.impl_->source);
  } catch (const toml::parse_error& e) {
    return make_error("{}:{}:{}: invalid TOML: {}", c.impl_->source, e.source().begin.line,
                      e.source().begin.column, e.description());
  }
  return c;
}

Expected<Config> Config::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("{}: cannot open the file", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path.string());
}

Expected<void> Config::apply_override(std::string_view assignment) {
  const auto eq = assignment.find('=');
  const std::string origin = fmt::format("--set {}", printable(assignment));
  if (eq == std::string_view::npos)
    return make_error("{}: expected KEY=VALUE (e.g. specimen.e0=0.66)", origin);
  auto trim = [](std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
  };
  const std::string key(trim(assignment.substr(0, eq)));
  const std::string value(trim(assignment.substr(eq + 1)));
  if (!valid_key(key)) return make_error("{}: '{}' is not a dotted key (a.b.c)", origin, printable(key));
  if (value.empty()) return make_error("{}: empty value for '{}'", origin, printable(key));
  toml::table parsed;
  bool ok = true;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    ok = false;
  }
  toml::table& parent = impl_->parent_of(key);
  const std::string leaf = split_key(key).back();
  if (ok && parsed.get("v") && parsed.size() == 1)
    assign_node(parent, leaf, *parsed.get("v"));
  else
    parent.insert_or_assign(leaf, value);  // not TOML: a plain string
  // Any override recorded for keys below this one is replaced by this one.
  for (auto it = impl_->override_origin.begin(); it != impl_->override_origin.end();)
    it = it->first.rfind(key + ".", 0) == 0 ? impl_->override_origin.erase(it) : std::next(it);
  impl_->override_origin[key] = origin;
  impl_->defaulted.erase(key);
  return {};
}

namespace {
template <class T>
void set_value(toml::table& parent, const std::string& leaf, T&& value) {
  parent.insert_or_assign(leaf, std::forward<T>(value));
}
}  // namespace

Config Config::empty(std::string source_name) {
  Config c;
  c.impl_->source = std::move(source_name);
  return c;
}

#define GRAINLAB_CONFIG_SET(TYPE, EXPR)                                            \
  void Config::set(std::string_view key, TYPE value, std::string origin) {         \
    const std::string k(key);                                                      \
    set_value(impl_->parent_of(k), split_key(k).back(), EXPR);                     \
    impl_->override_origin[k] = std::move(origin);                                 \
    impl_->defaulted.erase(k);                                                     \
  }
GRAINLAB_CONFIG_SET(double, value)
GRAINLAB_CONFIG_SET(std::int64_t, value)
GRAINLAB_CONFIG_SET(bool, value)
GRAINLAB_CONFIG_SET(std::string, std::move(value))
#undef GRAINLAB_CONFIG_SET

void Config::set(std::string_view key, const std::vector<double>& values, std::string origin) {
  toml::array a;
  for (double v : values) a.push_back(v);
  const std::string k(key);
  set_value(impl_->parent_of(k), split_key(k).back(), std::move(a));
  impl_->override_origin[k] = std::move(origin);
  impl_->defaulted.erase(k);
}

void Config::set(std::string_view key, const std::vector<std::string>& values, std::string origin) {
  toml::array a;
  for (const std::string& v : values) a.push_back(v);
  const std::string k(key);
  set_value(impl_->parent_of(k), split_key(k).back(), std::move(a));
  impl_->override_origin[k] = std::move(origin);
  impl_->defaulted.erase(k);
}

Expected<void> Config::apply_overrides(const std::vector<std::string>& assignments) {
  for (const auto& a : assignments)
    if (auto r = apply_override(a); !r) return r;
  return {};
}

Expected<std::vector<std::string>> Config::element_texts(std::string_view key) const {
  const toml::node* n = impl_->find(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->empty())
    return make_error("{}: {}: expected a non-empty array of values (e.g. [1.1, 1.4]), got {}", impl_->where(key), key,
                      n ? type_phrase(*n) : "nothing");
  std::vector<std::string> out;
  for (const toml::node& e : *a) {
    if (auto v = e.value_exact<std::string>()) out.push_back(*v);
    else if (auto i = e.value_exact<std::int64_t>()) out.push_back(fmt::format("{}", *i));
    else if (auto f = e.value_exact<double>()) out.push_back(fmt_num(*f));
    else if (auto b = e.value_exact<bool>()) out.push_back(*b ? "true" : "false");
    else return make_error("{}: {}: expected strings, numbers or booleans, got an element {}", impl_->where(key), key,
                           type_phrase(e));
  }
  return out;
}

void Config::set_element(std::string_view key, std::string_view array_key, std::size_t i, std::string origin) {
  const toml::node* n = impl_->find(array_key);
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || i >= a->size()) return;
  const toml::node& e = *a->get(i);  // copied before parent_of() may change the tree
  toml::table copy;
  assign_node(copy, "v", e);
  const std::string k(key);
  assign_node(impl_->parent_of(k), split_key(k).back(), *copy.get("v"));
  impl_->override_origin[k] = std::move(origin);
  impl_->defaulted.erase(k);
}

Expected<void> Config::copy_table(std::string_view from, std::string_view to) {
  const toml::node* n = impl_->find(from);
  if (!n || !n->is_table()) return make_error("{}: no table [{}] to copy", impl_->source, from);
  if (impl_->find(to)) return make_error("{}: [{}] exists already", impl_->where(to), to);
  // toml++ does not copy where a node was read, so each copied key's origin is recorded.
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  collect_leaves(*n->as_table(), "", leaves);
  std::vector<std::pair<std::string, std::string>> origins;
  for (const auto& [k, v] : leaves) origins.emplace_back(k, impl_->where(std::string(from) + "." + k));
  const toml::table copy = *n->as_table();
  const std::string t(to);
  impl_->parent_of(t).insert_or_assign(split_key(t).back(), copy);
  for (const auto& [k, o] : origins) impl_->override_origin[t + "." + k] = o;
  return {};
}

void Config::remove(std::string_view key) {
  const auto parts = split_key(key);
  toml::node* n = &impl_->root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    auto* t = n->as_table();
    if (!t || !(n = t->get(parts[i]))) return;
  }
  if (auto* t = n->as_table()) t->erase(parts.back());
}

bool Config::has(std::string_view key) const {
  return impl_->find(key) != nullptr && !impl_->defaulted.count(std::string(key));
}

void Config::mark_used(std::string_view key) { impl_->used.insert(std::string(key)); }

Expected<double> Config::number(std::string_view key, double def, const Range& range) {
  auto v = optional_number(key, range);
  if (!v) return v.error();
  if (v->has_value()) return **v;
  impl_->record_default(key, def);
  return def;
}

Expected<std::optional<double>> Config::optional_number(std::string_view key, const Range& range) {
  const std::string expected = range.describe().empty() ? "a number" : "a number " + range.describe();
  const toml::node* n = impl_->find(key);
  if (!n) return std::optional<double>{};
  impl_->used.insert(std::string(key));
  double v;
  if (auto i = n->as_integer())
    v = static_cast<double>(i->get());
  else if (auto f = n->as_floating_point())
    v = f->get();
  else
    return impl_->bad(key, expected, *n);
  if (!range.contains(v)) return impl_->bad(key, expected, *n);
  return std::optional<double>{v};
}

Expected<std::int64_t> Config::integer(std::string_view key, std::int64_t def, const Range& range) {
  const std::string expected =
      range.describe().empty() ? "an integer" : "an integer " + range.describe();
  const toml::node* n = impl_->find(key);
  if (!n) {
    impl_->record_default(key, def);
    return def;
  }
  impl_->used.insert(std::string(key));
  std::int64_t v;
  if (auto i = n->as_integer()) {
    v = i->get();
  } else if (auto f = n->as_floating_point();
             f && std::isfinite(f->get()) && std::floor(f->get()) == f->get() && std::abs(f->get()) < 9e15) {
    v = static_cast<std::int64_t>(f->get());
  } else {
    return impl_->bad(key, expected, *n);
  }
  if (!range.contains(static_cast<double>(v))) return impl_->bad(key, expected, *n);
  return v;
}

Expected<bool> Config::boolean(std::string_view key, bool def) {
  const toml::node* n = impl_->find(key);
  if (!n) {
    impl_->record_default(key, def);
    return def;
  }
  impl_->used.insert(std::string(key));
  if (auto b = n->as_boolean()) return b->get();
  return impl_->bad(key, "true or false", *n);
}

Expected<std::optional<std::string>> Config::optional_string(std::string_view key) {
  const toml::node* n = impl_->find(key);
  if (!n) return std::optional<std::string>{};
  impl_->used.insert(std::string(key));
  if (auto s = n->as_string()) return std::optional<std::string>{s->get()};
  return impl_->bad(key, "a string", *n);
}

Expected<std::string> Config::string(std::string_view key, std::string def) {
  auto v = optional_string(key);
  if (!v) return v.error();
  if (v->has_value()) return **v;
  impl_->record_default(key, def);
  return def;
}

Expected<std::string> Config::choice(std::string_view key, std::string def,
                                     const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  const toml::node* n = impl_->find(key);
  auto v = string(key, std::move(def));
  if (!v) return make_error("{}: {}: expected one of {}, got {}", impl_->where(key), key, list,
                            n ? type_phrase(*n) : "nothing");
  if (std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
    return make_error("{}: {}: expected one of {}, got \"{}\"", impl_->where(key), key, list, printable(*v));
  return v;
}

Expected<std::vector<double>> Config::numbers(std::string_view key, std::vector<double> def,
                                              const Range& range) {
  const std::string expected = range.describe().empty()
                                   ? "an array of numbers"
                                   : "an array of numbers, each " + range.describe();
  const toml::node* n = impl_->find(key);
  if (!n) {
    toml::array a;
    for (double d : def) a.push_back(d);
    impl_->record_default(key, a);
    return def;
  }
  impl_->used.insert(std::string(key));
  const auto* arr = n->as_array();
  if (!arr) return impl_->bad(key, expected, *n);
  std::vector<double> out;
  for (const auto& e : *arr) {
    double v;
    if (auto i = e.as_integer())
      v = static_cast<double>(i->get());
    else if (auto f = e.as_floating_point())
      v = f->get();
    else
      return make_error("{}: {}: expected {}, got an element {}", impl_->where(key), key, expected,
                        type_phrase(e));
    if (!range.contains(v))
      return make_error("{}: {}: expected {}, got an element {}", impl_->where(key), key, expected,
                        fmt_num(v));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Config::unknown_keys() const {
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  collect_leaves(impl_->root, "", leaves);
  std::stable_sort(leaves.begin(), leaves.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin.line < b.second->source().begin.line;
  });
  std::vector<std::string> out;
  for (const auto& [k, n] : leaves)
    if (!impl_->is_used(k)) out.push_back(k);
  return out;
}

std::vector<std::string> Config::child_names(std::string_view table, bool tables_only) const {
  std::vector<std::string> names;
  const std::string prefix = std::string(table) + ".";
  for (const std::string& k : unknown_keys()) {
    if (k.rfind(prefix, 0) != 0) continue;
    const std::string rest = k.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos && tables_only) continue;
    const std::string name = dot == std::string::npos ? rest : rest.substr(0, dot);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

Expected<void> Config::check_unknown() const {
  std::string msg;
  for (const auto& k : unknown_keys())
    msg += fmt::format("{}{}: unknown key '{}'", msg.empty() ? "" : "\n", impl_->where(k), printable(k));
  if (!msg.empty()) return Error{msg};
  return {};
}

std::string Config::origin(std::string_view key) const {
  if (!impl_->find(key)) return "default";
  return impl_->where(key);
}

const std::string& Config::source_name() const { return impl_->source; }

std::string Config::resolved_toml() const {
  std::ostringstream os;
  os << toml::toml_formatter{impl_->root} << '\n';
  return os.str();
}

std::string Config::resolved_json() const {
  std::ostringstream os;
  os << toml::json_formatter{impl_->root} << '\n';
  return os.str();
}

}  // namespace grainlab::config
