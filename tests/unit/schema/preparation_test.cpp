// The [preparation] reader: its defaults are packing::SpecimenDef's own (one place), every key is
// read and range-checked, and a count of steps stays an integer.
#include "schema/preparation.hpp"

#include <gtest/gtest.h>

#include <string>

namespace grainlab::schema {
namespace {

config::Config parsed(const std::string& text) {
  auto c = config::Config::parse(text, "p.toml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return std::move(c).value();
}

TEST(Preparation, DefaultsAreTheSpecimenDefsAndEveryKeyIsRead) {
  auto empty = parsed("[preparation]\n");
  packing::SpecimenDef d;
  ASSERT_TRUE(read_preparation(empty, "preparation", d));
  EXPECT_EQ(preparation_json(d), preparation_json(packing::SpecimenDef{}));

  // Every key of the writer, set to a value unlike its default, read back by the reader.
  nlohmann::json want = preparation_json(packing::SpecimenDef{});
  std::string text = "[preparation]\n";
  for (auto& [key, v] : want.items()) {
    if (v.is_number_integer() || v.is_number_unsigned()) v = v.get<std::int64_t>() + 1;
    else v = v.get<double>() * 0.5 + 1e-6;
    text += key + " = " + v.dump() + "\n";
  }
  auto c = parsed(text);
  packing::SpecimenDef r;
  auto ok = read_preparation(c, "preparation", r);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_TRUE(c.check_unknown()) << c.check_unknown().error().message;
  const nlohmann::json got = preparation_json(r);
  for (const auto& [key, v] : want.items()) EXPECT_DOUBLE_EQ(got[key].get<double>(), v.get<double>()) << key;
}

TEST(Preparation, BadValuesNameTheFileLineAndKey) {
  auto expect_error = [](const std::string& text, const std::string& part) {
    auto c = parsed("[preparation]\n" + text);
    packing::SpecimenDef d;
    auto r = read_preparation(c, "preparation", d);
    ASSERT_FALSE(r) << text;
    EXPECT_NE(r.error().message.find("p.toml:2"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
  };
  expect_error("max_iterations = 0\n", "preparation.max_iterations");
  expect_error("check_every = 1.5\n", "preparation.check_every");
  expect_error("expansion_rate = -1e-5\n", "preparation.expansion_rate");
  expect_error("growth_relaxation = 2\n", "preparation.growth_relaxation");
  expect_error("prep_max_steps = 0\n", "preparation.prep_max_steps");
}

}  // namespace
}  // namespace grainlab::schema
