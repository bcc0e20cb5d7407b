// Parameter space, evaluation log (replay, torn lines, fingerprints) and the optimiser loop on
// analytic functions with known minima, through the same code the DEM calibration uses.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "calibration/eval_log.hpp"
#include "calibration/optimiser.hpp"
#include "calibration/parameters.hpp"
#include "support.hpp"

namespace grainlab::calibration {
namespace {
namespace fs = std::filesystem;
using testing::temp_dir;

ParameterSpace mu_kn_space() {
  ParameterSpace s;
  s.params.push_back({"mu", 0.1, 0.9, false, {}, "t"});
  s.params.push_back({"k_n", 1e6, 1e9, true, {}, "t"});
  return s;
}

TEST(ParameterSpace, UnitMapping) {
  const ParameterSpace s = mu_kn_space();
  ASSERT_TRUE(s.validate());
  EXPECT_EQ(s.from_unit(0, 0.0), 0.1);
  EXPECT_EQ(s.from_unit(0, 1.0), 0.9);
  EXPECT_DOUBLE_EQ(s.from_unit(0, 0.25), 0.3);
  EXPECT_EQ(s.from_unit(1, 0.0), 1e6);
  EXPECT_EQ(s.from_unit(1, 1.0), 1e9);
  EXPECT_NEAR(s.from_unit(1, 0.5), std::sqrt(1e6 * 1e9), 1e-6 * std::sqrt(1e15));  // geometric middle
  EXPECT_NEAR(s.from_unit(1, 1.0 / 3.0), 1e7, 1e-3);                               // one decade per 1/3
  for (double u : {0.0, 0.123, 0.5, 0.999}) {
    EXPECT_NEAR(s.to_unit(0, s.from_unit(0, u)), u, 1e-14);
    EXPECT_NEAR(s.to_unit(1, s.from_unit(1, u)), u, 1e-14);
  }
  EXPECT_EQ(s.from_unit(0, -0.5), 0.1);  // clamped
  const auto st = s.start_unit();
  EXPECT_EQ(st[0], 0.5);
}

TEST(ParameterSpace, BadBoundsAreRefused) {
  ParameterSpace s;
  s.params.push_back({"mu", 0.8, 0.2, false, {}, "c.toml:3"});
  auto r = s.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("c.toml:3"), std::string::npos);
  EXPECT_NE(r.error().message.find("lo < hi"), std::string::npos);
  s.params[0] = {"k_n", 0.0, 1e8, true, {}, "c.toml:9"};
  r = s.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("log = true needs lo > 0"), std::string::npos);
  s.params[0] = {"mu", 0.2, 0.8, false, 0.9, "c.toml:4"};
  EXPECT_FALSE(s.validate());
  EXPECT_FALSE(ParameterSpace{}.validate());
}

TEST(EvaluationLog, AppendsAndReplaysExactValues) {
  const fs::path d = temp_dir("log");
  const fs::path f = d / "evaluations.jsonl";
  const std::vector<double> x1{0.1 + 0.2, 3.0e7 / 7.0}, x2{0.45, 1e-300};
  {
    auto log = EvaluationLog::open(f, {"mu", "k_n"}, "abc");
    ASSERT_TRUE(log) << log.error().message;
    Evaluation e;
    e.x = x1;
    e.total = 0.125;
    e.terms = {{"drained_q", 0.25}, {"unused", std::nan("")}};
    e.folder = "evals/1";
    ASSERT_TRUE(log->append(e));
    e.x = x2;
    e.total = 1.0 / 3.0;
    ASSERT_TRUE(log->append(e));
    e.ok = false;
    e.error = "boom";
    e.x = {0.5, 0.5};
    ASSERT_TRUE(log->append(e));
  }
  auto log = EvaluationLog::open(f, {"mu", "k_n"}, "abc");
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->entries().size(), 3u);
  const Evaluation* a = log->find(x1);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->x, x1);  // bit-exact
  EXPECT_EQ(a->total, 0.125);
  EXPECT_EQ(a->terms.count("unused"), 0u);  // NaN terms are not written
  ASSERT_NE(log->find(x2), nullptr);
  EXPECT_EQ(log->find(x2)->total, 1.0 / 3.0);
  EXPECT_EQ(log->find(std::vector<double>{0.5, 0.5}), nullptr);  // failed: not replayed
  EXPECT_EQ(log->find(std::vector<double>{0.45, std::nextafter(1e-300, 1.0)}), nullptr);
  // Another parameter set or objective: refused.
  EXPECT_FALSE(EvaluationLog::open(f, {"mu"}, "abc"));
  auto other = EvaluationLog::open(f, {"mu", "k_n"}, "xyz");
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("another objective"), std::string::npos);
}

TEST(EvaluationLog, TornLastLineIsDropped) {
  const fs::path d = temp_dir("torn");
  const fs::path f = d / "evaluations.jsonl";
  {
    auto log = EvaluationLog::open(f, {"mu"}, "fp");
    ASSERT_TRUE(log);
    Evaluation e;
    e.x = {0.3};
    e.total = 2;
    ASSERT_TRUE(log->append(e));
  }
  std::ofstream(f, std::ios::app) << R"({"index":1,"params":{"mu":0.4},"ok":tr)";  // killed mid-write
  auto log = EvaluationLog::open(f, {"mu"}, "fp");
  ASSERT_TRUE(log) << log.error().message;
  EXPECT_EQ(log->entries().size(), 1u);
  EXPECT_EQ(log->warnings().size(), 1u);
  Evaluation e;
  e.x = {0.5};
  e.total = 1;
  ASSERT_TRUE(log->append(e));
  auto again = EvaluationLog::open(f, {"mu"}, "fp");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->entries().size(), 2u);
  // A bad line in the middle is an error naming the line.
  std::ofstream(d / "bad.jsonl") << R"({"schema":"grainlab.calibration-log/1","parameters":["mu"],"objective":"fp"})" << "\n"
                                 << "not json\n"
                                 << R"({"index":1,"params":{"mu":0.4},"ok":true,"total":1})" << "\n";
  auto bad = EvaluationLog::open(d / "bad.jsonl", {"mu"}, "fp");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.jsonl:2"), std::string::npos) << bad.error().message;
}

/// f(mu, k_n) = ((mu − 0.3)/0.1)² + (log10(k_n/2e7))², minimum 0 at (0.3, 2e7); counts calls.
struct Quadratic {
  int calls = 0;
  Objective fn() {
    return [this](std::span<const double> x) -> Expected<ObjectiveValue> {
      ++calls;
      const double a = (x[0] - 0.3) / 0.1, b = std::log10(x[1] / 2e7);
      return ObjectiveValue{a * a + b * b, {{"a", a * a}, {"b", b * b}}, "f"};
    };
  }
};

TEST(Optimiser, RecoversTheMinimumOfAQuadraticWithEveryAlgorithm) {
  for (const std::string name : {"bobyqa", "neldermead", "cobyla", "sbplx"}) {
    const fs::path d = temp_dir("quad-" + name);
    auto log = EvaluationLog::open(d / "log.jsonl", {"mu", "k_n"}, "q");
    ASSERT_TRUE(log);
    OptimiserDef def;
    def.algorithm = parse_algorithm(name).value();
    def.max_evaluations = 400;
    def.xtol = 1e-7;
    Quadratic q;
    auto r = optimise(mu_kn_space(), def, *log, q.fn());
    ASSERT_TRUE(r) << name << ": " << r.error().message;
    EXPECT_NEAR(r->best_x[0], 0.3, 1e-4) << name;
    EXPECT_NEAR(r->best_x[1] / 2e7, 1.0, 1e-3) << name;
    EXPECT_LT(r->best_total, 1e-6) << name;
    EXPECT_EQ(r->computed, static_cast<std::size_t>(q.calls)) << name;
    EXPECT_EQ(r->computed + r->replayed, r->evaluations) << name;
  }
}

TEST(Optimiser, OneParameter) {
  ParameterSpace s;
  s.params.push_back({"mu", 0.2, 0.8, false, {}, "t"});
  const fs::path d = temp_dir("quad1");
  auto log = EvaluationLog::open(d / "log.jsonl", {"mu"}, "q");
  ASSERT_TRUE(log);
  OptimiserDef def;
  def.max_evaluations = 60;
  def.xtol = 1e-6;
  int calls = 0;
  auto r = optimise(s, def, *log, [&](std::span<const double> x) -> Expected<ObjectiveValue> {
    ++calls;
    return ObjectiveValue{std::pow((x[0] - 0.35) / 0.6, 2), {}, ""};
  });
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->best_x[0], 0.35, 1e-4);
  EXPECT_LE(calls, 60);
}

TEST(Optimiser, InitialGridFindsTheDeeperOfTwoValleys) {
  // f = min((x − 0.8)² + 0.05, (x − 0.15)²): from the start 0.6 a local search ends in the
  // shallow valley at 0.8 (f = 0.05); the grid 0.125, 0.375, 0.625, 0.875 finds the deeper one.
  ParameterSpace s;
  s.params.push_back({"mu", 0.0, 1.0, false, 0.6, "t"});
  auto fn = [](std::span<const double> x) -> Expected<ObjectiveValue> {
    return ObjectiveValue{std::min(std::pow(x[0] - 0.8, 2) + 0.05, std::pow(x[0] - 0.15, 2)), {}, ""};
  };
  OptimiserDef def;
  def.max_evaluations = 80;
  def.xtol = 1e-7;
  {
    auto log = EvaluationLog::open(temp_dir("grid0") / "log.jsonl", {"mu"}, "g");
    ASSERT_TRUE(log);
    auto r = optimise(s, def, *log, fn);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->best_x[0], 0.8, 1e-3);  // the local answer
  }
  def.initial_grid = 4;
  auto log = EvaluationLog::open(temp_dir("grid4") / "log.jsonl", {"mu"}, "g");
  ASSERT_TRUE(log);
  auto r = optimise(s, def, *log, fn);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->best_x[0], 0.15, 1e-4);
  ASSERT_GE(r->sequence.size(), 5u);
  EXPECT_NEAR(r->sequence[0].x[0], 0.6, 1e-12);    // the start point first
  EXPECT_NEAR(r->sequence[1].x[0], 0.125, 1e-12);  // then the grid
  EXPECT_NEAR(r->sequence[4].x[0], 0.875, 1e-12);
}

TEST(Optimiser, ResumedRunReplaysTheLogWithoutCallingTheObjective) {
  const fs::path d = temp_dir("resume");
  OptimiserDef def;
  def.max_evaluations = 30;
  def.xtol = 1e-9;
  // Uninterrupted reference run.
  Quadratic ref;
  std::vector<Evaluation> ref_seq;
  {
    auto log = EvaluationLog::open(d / "ref.jsonl", {"mu", "k_n"}, "q");
    ASSERT_TRUE(log);
    auto r = optimise(mu_kn_space(), def, *log, ref.fn());
    ASSERT_TRUE(r);
    ref_seq = r->sequence;
    EXPECT_LE(r->evaluations, 30u);
    EXPECT_GT(r->evaluations, 12u);
    EXPECT_EQ(r->computed, static_cast<std::size_t>(ref.calls));
  }
  // The same run again on its own log: every value from the log, 0 calls, same result.
  {
    Quadratic again;
    auto log = EvaluationLog::open(d / "ref.jsonl", {"mu", "k_n"}, "q");
    ASSERT_TRUE(log);
    auto r = optimise(mu_kn_space(), def, *log, again.fn());
    ASSERT_TRUE(r);
    EXPECT_EQ(again.calls, 0);
    EXPECT_EQ(r->replayed, ref_seq.size());
    ASSERT_EQ(r->sequence.size(), ref_seq.size());
    for (std::size_t k = 0; k < ref_seq.size(); ++k) EXPECT_EQ(r->sequence[k].x, ref_seq[k].x);
    EXPECT_EQ(log->entries().size(), static_cast<std::size_t>(ref.calls));  // nothing appended
  }
  // Stopped after 12 values, then resumed with the full budget: the first part comes from the
  // log, only the rest is computed, and the path is the uninterrupted one.
  int first_calls = 0;
  {
    OptimiserDef first = def;
    first.max_evaluations = 12;
    Quadratic a;
    auto log = EvaluationLog::open(d / "split.jsonl", {"mu", "k_n"}, "q");
    ASSERT_TRUE(log);
    auto r = optimise(mu_kn_space(), first, *log, a.fn());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->evaluations, 12u);
    first_calls = a.calls;
  }
  {
    Quadratic b;
    auto log = EvaluationLog::open(d / "split.jsonl", {"mu", "k_n"}, "q");
    ASSERT_TRUE(log);
    auto r = optimise(mu_kn_space(), def, *log, b.fn());
    ASSERT_TRUE(r);
    EXPECT_GT(first_calls, 0);
    EXPECT_EQ(first_calls + b.calls, ref.calls);
    ASSERT_EQ(r->sequence.size(), ref_seq.size());
    for (std::size_t k = 0; k < ref_seq.size(); ++k) EXPECT_EQ(r->sequence[k].x, ref_seq[k].x) << k;
  }
}

TEST(Optimiser, AFailedEvaluationStopsTheRunAndIsLogged) {
  const fs::path d = temp_dir("fail");
  auto log = EvaluationLog::open(d / "log.jsonl", {"mu", "k_n"}, "q");
  ASSERT_TRUE(log);
  int calls = 0;
  auto r = optimise(mu_kn_space(), {}, *log, [&](std::span<const double>) -> Expected<ObjectiveValue> {
    if (++calls == 3) return make_error("DEM blew up");
    return ObjectiveValue{1.0 * calls, {}, ""};
  });
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("DEM blew up"), std::string::npos);
  ASSERT_EQ(log->entries().size(), 3u);
  EXPECT_FALSE(log->entries()[2].ok);
}

}  // namespace
}  // namespace grainlab::calibration
