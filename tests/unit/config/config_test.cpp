#include "config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
