#pragma once
// grainlab::config — TOML run configurations with overrides, typed getters and provenance.
//
// The only module that includes toml++ (the header exposes no toml++ type). Typical use:
//
//   auto cfg = config::Config::load("specimen.toml");            // parse the file
//   if (!cfg) return fail(cfg.error());
//   for (auto& s : sets) if (auto r = cfg->apply_override(s); !r) return fail(r.error());
//   auto e0 = cfg->number("specimen.e0", 0.66, config::Range::open(0, 3));   // (0, 3)
//   auto n  = cfg->integer("specimen.spheres", 2429, config::Range::closed(1, 1e8));
//   auto m  = cfg->choice("specimen.method", "study", {"study", "friction"});
//   if (auto r = cfg->check_unknown(); !r) return fail(r.error());  // after all getters ran
//   write(cfg->resolved_toml());                                     // config.resolved.toml
//
// Keys are dotted paths into nested tables ("specimen.e0" = key e0 of table [specimen]).
// Getters return the value from the file (or an override), else the default, and record the key
// as used; the default is recorded too, so resolved_toml() gives every setting the run used.
// Errors name where the value came from and what was expected:
//     specimen.toml:7: specimen.e0: expected a number in (0, 3), got 3.5
//     --set specimen.e0=abc: specimen.e0: expected a number in (0, 3), got a string
// check_unknown() lists every key that no getter asked for:
//     specimen.toml:9: unknown key 'specimen.eo'
//
// Overrides: "key.sub=value", the value parsed as a TOML value (3, 1e-3, true, "text", [1, 2]);
// a value that is not valid TOML is taken as a plain string (method=friction).
// Integers are accepted where a number is expected; a number with a fractional part is not
// accepted where an integer is expected.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::config {

/// An allowed interval for number() and integer(). Default: any finite value.
struct Range {
  double lo = -1e308, hi = 1e308;
  bool lo_open = false, hi_open = false;
  bool bounded_lo = false, bounded_hi = false;
  static Range any() { return {}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true, true, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false, true, true}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false, true, true}; }
  static Range closed_open(double lo, double hi) { return {lo, hi, false, true, true, true}; }
  static Range positive() { return {0, 1e308, true, false, true, false}; }   ///< (0, ∞)
  static Range non_negative() { return {0, 1e308, false, false, true, false}; }  ///< [0, ∞)
  bool contains(double v) const;
  std::string describe() const;  ///< "in (0, 3)", "> 0", "≥ 0", "" for any
};

class Config {
 public:
  Config();
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  Config(const Config&);
  Config& operator=(const Config&);

  /// Parses a TOML file; errors give FILE:LINE:COLUMN and the parser's message.
  static Expected<Config> load(const std::filesystem::path& path);
  /// Parses TOML text; `source_name` is used in messages in place of a file name.
  static Expected<Config> parse(std::string_view text, std::string source_name);

  /// Applies one "key.sub=value" override (see the header comment). Replaces a value of any
  /// type; creates tables on the way when needed.
  Expected<void> apply_override(std::string_view assignment);
  Expected<void> apply_overrides(const std::vector<std::string>& assignments);

  /// Sets one value from a program's own options (grainlab triaxial's flags): no text is
  /// parsed; `origin` names where it came from in messages ("--kn 3e7"), as "--set …" does for
  /// an override. Creates tables on the way when needed.
  void set(std::string_view key, double value, std::string origin);
  void set(std::string_view key, std::int64_t value, std::string origin);
  void set(std::string_view key, bool value, std::string origin);
  void set(std::string_view key, std::string value, std::string origin);
  void set(std::string_view key, const std::vector<double>& values, std::string origin);
  void set(std::string_view key, const std::vector<std::string>& values, std::string origin);
  /// An empty configuration named `source_name` in messages, to be filled by set().
  static Config empty(std::string source_name);

  // For expanding a study's [sweep] (study/sweep.hpp): copies of tables and values, each key
  // keeping where it came from in messages.
  /// The elements of the array at `key` as text (a string's value, a number or boolean as
  /// written); an error naming the key unless it is a non-empty array of strings, numbers or
  /// booleans.
  Expected<std::vector<std::string>> element_texts(std::string_view key) const;
  /// Sets `key` to element `i` of the array at `array_key`, its type kept; messages about `key`
  /// name `origin`.
  void set_element(std::string_view key, std::string_view array_key, std::size_t i, std::string origin);
  /// Copies the table at `from` (every key, messages naming the lines they were copied from)
  /// to `to`, which must not exist.
  Expected<void> copy_table(std::string_view from, std::string_view to);
  /// Removes a key or table; nothing when absent.
  void remove(std::string_view key);

  /// True if the key is present (file or override). Does not mark it used.
  bool has(std::string_view key) const;

  // Typed getters: the value if present (checked), else the default. All mark the key used.
  Expected<double> number(std::string_view key, double def, const Range& range = {});
  Expected<std::int64_t> integer(std::string_view key, std::int64_t def, const Range& range = {});
  Expected<bool> boolean(std::string_view key, bool def);
  Expected<std::string> string(std::string_view key, std::string def);
  /// A string that must be one of `allowed`.
  Expected<std::string> choice(std::string_view key, std::string def,
                               const std::vector<std::string>& allowed);
  /// An optional value: std::nullopt when absent (nothing recorded), else checked.
  Expected<std::optional<double>> optional_number(std::string_view key, const Range& range = {});
  Expected<std::optional<std::string>> optional_string(std::string_view key);
  /// An array of numbers (each checked against the range); the default when absent.
  Expected<std::vector<double>> numbers(std::string_view key, std::vector<double> def,
                                        const Range& range = {});

  /// Marks a key (and everything under it) as used without reading it.
  void mark_used(std::string_view key);

  /// Fails listing every present key that no getter used, one per line:
  /// "FILE:LINE: unknown key 'a.b'" (overrides: "--set a.b=...: unknown key 'a.b'").
  Expected<void> check_unknown() const;
  /// Present keys that were not used (dotted), in file order.
  std::vector<std::string> unknown_keys() const;
  /// Names directly under `table` among the keys not used yet, in file order, each once:
  /// "tests" → {"test1", "test2"} for [tests.test1] and [tests.test2]. With tables_only, a plain
  /// value directly under `table` (tests.x = 1) is not a name.
  std::vector<std::string> child_names(std::string_view table, bool tables_only) const;

  /// Where a key's value came from: "FILE:LINE", "--set KEY=VALUE", or "default".
  std::string origin(std::string_view key) const;
  /// The name given to load/parse.
  const std::string& source_name() const;

  /// The resolved configuration as TOML: the file's values, overrides applied, and the
  /// defaults that getters supplied. Used for provenance (config.resolved.toml).
  std::string resolved_toml() const;
  /// The same as JSON text (tables → objects), for records that compare inputs key by key.
  std::string resolved_json() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainlab::config
