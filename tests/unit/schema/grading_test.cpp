#include "schema/grading.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/scratch.hpp"

namespace grainlab::schema {
namespace {

config::Config parsed(const std::string& text) {
  auto c = config::Config::parse(text, "g.toml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return std::move(c).value();
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(Grading, AFamilyByItsD50AndCu) {
  auto c = parsed("[gradings.g]\ncu = 2.5\nd50_mm = 0.9\n");
  auto g = read_grading(c, "gradings.g", ".");
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_FALSE(g->curve);
  auto curve = g->make_curve();
  ASSERT_TRUE(curve) << curve.error().message;
  // Log-linear: exactly the asked d50 and Cu (d60/d10).
  const auto ch = curve->characteristics();
  EXPECT_NEAR(ch.d50, 0.9e-3, 1e-12);
  EXPECT_NEAR(ch.cu, 2.5, 1e-9);
  EXPECT_EQ(g->summary().cu, 2.5);
}

TEST(Grading, PointsAndAFileGiveTheirOwnD50AndCu) {
  // Log-linear between 0.5 and 2 mm at 0 and 100 %: d_x = 0.5·4^(x/100) mm, so d50 = 1 mm and
  // Cu = 4^0.5 = 2.
  auto c = parsed("[grading]\nd_mm = [0.5, 2.0]\npassing_percent = [0, 100]\n");
  auto g = read_grading(c, "grading", ".");
  ASSERT_TRUE(g) << g.error().message;
  ASSERT_TRUE(g->curve);
  EXPECT_NEAR(g->summary().d50_m, 1.0e-3, 1e-9);
  EXPECT_NEAR(g->summary().cu, 2.0, 1e-9);
  EXPECT_TRUE(c.check_unknown());

  const auto dir = test::scratch_dir("schema-grading", "sieve");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "sieve.csv");
    f << "d_mm,passing_percent\n0.5,0\n2.0,100\n";
  }
  auto cf = parsed("[grading]\nfile = \"sieve.csv\"\n");
  auto gf = read_grading(cf, "grading", dir);
  ASSERT_TRUE(gf) << gf.error().message;
  EXPECT_NEAR(gf->summary().cu, 2.0, 1e-9);
  std::filesystem::remove_all(dir);
}

TEST(Grading, BadInputNamesTheKey) {
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {"[grading]\ncu = 0.5\n", "g.toml:2: grading.cu"},
      {"[grading]\nfamily = \"gap\"\n", "grading.family"},
      {"[grading]\nfile = \"x.csv\"\nd_mm = [1, 2]\npassing_percent = [0, 100]\n", "not both"},
      {"[grading]\nd_mm = [1, 2, 3]\npassing_percent = [0, 100]\n", "same length"},
      {"[grading]\nfile = \"no-such-file.csv\"\n", "grading.file"},
      {"[grading]\ncu = 2\ndmin_mm = 0.1\n", "lognormal family only"},
      {"[grading]\ncu = 2\ndmin_mm = 0.1\n", "g.toml:3: [grading]"},
  };
  for (const Case& k : cases) {
    auto c = parsed(k.text);
    auto g = read_grading(c, "grading", ".");
    ASSERT_FALSE(g) << k.text;
    EXPECT_TRUE(contains(g.error().message, k.expect)) << k.text << " → " << g.error().message;
  }
}

}  // namespace
}  // namespace grainlab::schema
