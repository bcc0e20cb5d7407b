#include "config/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

using grainlab::config::Config;
using grainlab::config::Range;

namespace {

template <class T>
T V(grainlab::Expected<T> e) {
  EXPECT_TRUE(e) << (e ? "" : e.error().message);
  return e ? std::move(e).value() : T{};
}

const char* kText = R"(# a specimen
[specimen]
e0 = 0.66
spheres = 2429
method = "study"
seed = 7

[specimen.grading]
cu = 1.1
)";

Config parsed() {
  auto c = Config::parse(kText, "spec.toml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return std::move(c).value();
}

}  // namespace

TEST(Config, TypedGettersReadValuesAndDefaults) {
  Config c = parsed();
  EXPECT_DOUBLE_EQ(V(c.number("specimen.e0", 0.5, Range::open(0, 3))), 0.66);
  EXPECT_EQ(V(c.integer("specimen.spheres", 1)), 2429);
  EXPECT_DOUBLE_EQ(V(c.number("specimen.spheres", 0)), 2429.0);  // integer accepted as number
  EXPECT_EQ(V(c.choice("specimen.method", "x", {"study", "friction"})), "study");
  EXPECT_DOUBLE_EQ(V(c.number("specimen.grading.cu", 0)), 1.1);
  EXPECT_DOUBLE_EQ(V(c.number("specimen.p0_kPa", 400)), 400.0);  // default
  EXPECT_EQ(c.origin("specimen.p0_kPa"), "default");
  EXPECT_EQ(c.origin("specimen.e0"), "spec.toml:3");
  EXPECT_FALSE(c.has("specimen.p0_kPa"));
  EXPECT_TRUE(c.has("specimen.e0"));
}

TEST(Config, RangeErrorNamesFileLineKeyAndExpectation) {
  auto c = Config::parse("[specimen]\n\ne0 = 3.5\n", "bad.toml");
  ASSERT_TRUE(c);
  auto v = c->number("specimen.e0", 0.6, Range::open(0, 3));
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().message, "bad.toml:3: specimen.e0: expected a number in (0, 3), got 3.5");
}

TEST(Config, TypeErrorsAreReported) {
  auto c = Config::parse("n = 2.5\ns = 3\nb = \"yes\"\nm = \"odd\"\n", "t.toml");
  ASSERT_TRUE(c);
  auto n = c->integer("n", 1);
  ASSERT_FALSE(n);
  EXPECT_EQ(n.error().message, "t.toml:1: n: expected an integer, got 2.5");
  auto s = c->string("s", "");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "t.toml:2: s: expected a string, got 3");
  auto b = c->boolean("b", false);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().message, "t.toml:3: b: expected true or false, got a string \"yes\"");
  auto m = c->choice("m", "a", {"a", "b"});
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message, "t.toml:4: m: expected one of \"a\", \"b\", got \"odd\"");
}

TEST(Config, IntegralFloatAcceptedAsInteger) {
  auto c = Config::parse("n = 1e4\n", "t.toml");
  ASSERT_TRUE(c);
  EXPECT_EQ(V(c->integer("n", 1)), 10000);
}

TEST(Config, UnknownKeysAreRejectedWithTheirLine) {
  auto c = Config::parse("[specimen]\ne0 = 0.6\neo = 0.7\n[other]\nx = 1\n", "u.toml");
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->number("specimen.e0", 0));
  auto r = c->check_unknown();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "u.toml:3: unknown key 'specimen.eo'\nu.toml:5: unknown key 'other.x'");
  c->mark_used("other");
  auto r2 = c->check_unknown();
  ASSERT_FALSE(r2);
  EXPECT_EQ(r2.error().message, "u.toml:3: unknown key 'specimen.eo'");
}

TEST(Config, ParseErrorGivesLineAndColumn) {
  auto c = Config::parse("a = 1\nb = = 2\n", "p.toml");
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().message.rfind("p.toml:2:", 0), 0u) << c.error().message;
}

TEST(Config, MissingFileIsNamed) {
  auto c = Config::load("/nonexistent/dir/x.toml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("/nonexistent/dir/x.toml"), std::string::npos);
}

TEST(Config, OverridesParseTomlValuesAndFallBackToStrings) {
  Config c = parsed();
  ASSERT_TRUE(c.apply_overrides({"specimen.e0=0.7", "specimen.method=friction", "run.flag=true",
                                 "specimen.name=\"a b\"", "new.table.x=1e-3", "specimen.list=[1, 2.5]"}));
  EXPECT_DOUBLE_EQ(V(c.number("specimen.e0", 0)), 0.7);
  EXPECT_EQ(V(c.string("specimen.method", "")), "friction");
  EXPECT_TRUE(V(c.boolean("run.flag", false)));
  EXPECT_EQ(V(c.string("specimen.name", "")), "a b");
  EXPECT_DOUBLE_EQ(V(c.number("new.table.x", 0)), 1e-3);
  EXPECT_EQ(V(c.numbers("specimen.list", {})), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(c.origin("specimen.e0"), "--set specimen.e0=0.7");
  auto bad = c.apply_override("specimen.e0");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("expected KEY=VALUE"), std::string::npos);
}

TEST(Config, ValuesSetByAProgramKeepTheirTypesAndNameTheirOrigin) {
  Config c = Config::empty("grainlab triaxial options");
  c.set("materials.m.kn_N_per_m", 3e7, "--kn");
  c.set("specimens.s.spheres", std::int64_t{300}, "--spheres");
  c.set("outputs.contact_network", true, "--contacts");
  c.set("tests.t.loading", std::string("CIUC"), "--type");
  c.set("outputs.snapshots", std::vector<double>{0, 0.05}, "--snapshots");
  EXPECT_TRUE(c.has("materials.m.kn_N_per_m"));
  EXPECT_DOUBLE_EQ(V(c.number("materials.m.kn_N_per_m", 0)), 3e7);
  EXPECT_EQ(V(c.integer("specimens.s.spheres", 0)), 300);
  EXPECT_TRUE(V(c.boolean("outputs.contact_network", false)));
  EXPECT_EQ(V(c.string("tests.t.loading", "")), "CIUC");
  EXPECT_EQ(V(c.numbers("outputs.snapshots", {})), (std::vector<double>{0, 0.05}));
  EXPECT_EQ(c.origin("materials.m.kn_N_per_m"), "--kn");
  // An error names the option the value came from, and an override replaces it (and its origin).
  c.set("materials.m.ks_N_per_m", -1.0, "--ks");
  auto bad = c.number("materials.m.ks_N_per_m", 1e7, Range::positive());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "--ks: materials.m.ks_N_per_m: expected a number > 0, got -1");
  ASSERT_TRUE(c.apply_override("materials.m.ks_N_per_m=2e6"));
  EXPECT_DOUBLE_EQ(V(c.number("materials.m.ks_N_per_m", 1e7, Range::positive())), 2e6);
  EXPECT_EQ(c.origin("materials.m.ks_N_per_m"), "--set materials.m.ks_N_per_m=2e6");
  EXPECT_TRUE(c.check_unknown());
}

TEST(Config, OverrideErrorsNameTheOverride) {
  Config c = parsed();
  ASSERT_TRUE(c.apply_override("specimen.e0=abc"));
  auto v = c.number("specimen.e0", 0.6, Range::open(0, 3));
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().message,
            "--set specimen.e0=abc: specimen.e0: expected a number in (0, 3), got a string \"abc\"");
}

TEST(Config, ResolvedTomlRoundTripsWithDefaults) {
  Config c = parsed();
  ASSERT_TRUE(c.apply_override("specimen.e0=0.7"));
  ASSERT_TRUE(c.number("specimen.e0", 0));
  ASSERT_TRUE(c.number("specimen.p0_kPa", 400));
  ASSERT_TRUE(c.boolean("run.json", false));
  const std::string text = c.resolved_toml();
  auto back = Config::parse(text, "resolved.toml");
  ASSERT_TRUE(back) << text;
  EXPECT_DOUBLE_EQ(V(back->number("specimen.e0", 0)), 0.7);
  EXPECT_DOUBLE_EQ(V(back->number("specimen.p0_kPa", 0)), 400);
  EXPECT_EQ(V(back->integer("specimen.spheres", 0)), 2429);
  EXPECT_FALSE(V(back->boolean("run.json", true)));
  EXPECT_TRUE(back->has("specimen.p0_kPa"));
}

TEST(Config, RangeDescriptions) {
  EXPECT_EQ(Range::open(0, 3).describe(), "in (0, 3)");
  EXPECT_EQ(Range::closed(1, 2).describe(), "in [1, 2]");
  EXPECT_EQ(Range::positive().describe(), "> 0");
  EXPECT_FALSE(Range::positive().contains(0));
  EXPECT_TRUE(Range::non_negative().contains(0));
  EXPECT_FALSE(Range::any().contains(std::nan("")));
}

namespace {
// True when the text holds nothing a terminal would act on: no control bytes but LF and tab, no
// C1 control, no byte outside valid UTF-8.
bool terminal_safe(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) return false;
    if (c >= 0x80) {
      const std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
      if (n == 0 || i + n > s.size()) return false;
      for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
      if (c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) return false;
      i += n - 1;
    }
  }
  return true;
}
}  // namespace

// A binary file given as a config is refused with its name and the first binary byte, and none
// of its bytes is echoed.
TEST(Config, BinaryFileIsRefusedWithoutEchoingIt) {
  const auto dir = std::filesystem::temp_directory_path() / ("grainlab_config_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto png = dir / "specimen.toml";
  std::ofstream(png, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\x1b[2J", 20);
  auto c = Config::load(png);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().message,
            png.string() + ": binary data at byte 1 (0x89, line 1): expected a TOML text file (UTF-8)");
  // Text first, then a NUL: the byte and its line are named.
  auto nul = Config::parse(std::string("a = 1\nb = \"x\0y\"\n", 16), "n.toml");
  ASSERT_FALSE(nul);
  EXPECT_EQ(nul.error().message, "n.toml: binary data at byte 13 (0x00, line 2): expected a TOML text file (UTF-8)");
  auto u16 = Config::parse(std::string("\xFF\xFE"
                                       "a\0 \0=\0",
                                       8),
                           "w.toml");
  ASSERT_FALSE(u16);
  EXPECT_NE(u16.error().message.find("w.toml: UTF-16 text"), std::string::npos) << u16.error().message;
  for (const auto* m : {&c.error().message, &nul.error().message, &u16.error().message})
    EXPECT_TRUE(terminal_safe(*m)) << *m;
  std::filesystem::remove_all(dir);
}

// TOML strings and quoted keys may hold control characters as \u escapes: messages that quote
// them escape them again instead of sending them to the terminal.
TEST(Config, ControlCharactersInValuesAndKeysAreEscapedInMessages) {
  auto c = Config::parse("[specimen]\nmethod = \"\\u001b[2Jstudy\\u009b\"\n\"\\u001b[31m\" = 1\n", "e.toml");
  ASSERT_TRUE(c) << c.error().message;
  auto n = c->number("specimen.method", 0);
  ASSERT_FALSE(n);
  EXPECT_EQ(n.error().message, "e.toml:2: specimen.method: expected a number, got a string \"\\x1B[2Jstudy\\u009B\"");
  auto ch = c->choice("specimen.method", "study", {"study", "friction"});
  ASSERT_FALSE(ch);
  EXPECT_TRUE(terminal_safe(ch.error().message)) << ch.error().message;
  auto u = c->check_unknown();
  ASSERT_FALSE(u);
  EXPECT_EQ(u.error().message, "e.toml:3: unknown key 'specimen.\\x1B[31m'");
  ASSERT_TRUE(
      c->apply_override("specimen.x=\x07"
                        "bell"));
  auto o = c->number("specimen.x", 0);
  ASSERT_FALSE(o);
  EXPECT_TRUE(terminal_safe(o.error().message)) << o.error().message;
}
