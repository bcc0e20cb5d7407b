// grainlab report on studies whose summaries record the specimen's state (/specimen/state,
// /specimen/size): the state columns of the table, the state maps (D_r and ψ against Cu, marked
// by kind of undrained response and labelled with q_s and q_pt) and the critical state line of
// each grading that has one; and older summaries without a state record (dashes, figures skipped).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "analysis/critical_state_line.hpp"
#include "report/report.hpp"
#include "synthetic_study.hpp"

namespace grainlab::report {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path temp_root() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / fmt::format("grainlab-state-report-{}", ::getpid());
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_root(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const temp_cleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t k = s.find(what); k != std::string::npos; k = s.find(what, k + 1)) ++n;
  return n;
}

std::string strip_tags(const std::string& s) { return std::regex_replace(s, std::regex("<[^>]*>"), ""); }

// The cells of table `id` by column title, for the row whose first cell is `test`.
std::map<std::string, std::string> row_of(const std::string& html, const std::string& id, const std::string& test) {
  std::map<std::string, std::string> out;
  const std::size_t a = html.find("<table id=\"" + id + "\">");
  if (a == std::string::npos) return out;
  const std::string table = html.substr(a, html.find("</table>", a) - a);
  std::vector<std::string> head;
  const std::regex th("<th[^>]*>(.*?)</th>");
  const std::size_t h_end = table.find("</tr>");
  const std::string header = table.substr(0, h_end);
  for (auto it = std::sregex_iterator(header.begin(), header.end(), th); it != std::sregex_iterator(); ++it)
    head.push_back((*it)[1]);
  const std::regex tr("<tr><td[^>]*>" + test + "</td>.*?</tr>");
  std::smatch m;
  if (!std::regex_search(table, m, tr)) return out;
  const std::string row = m[0];
  const std::regex td("<td[^>]*>(.*?)</td>");
  std::size_t k = 0;
  for (auto it = std::sregex_iterator(row.begin(), row.end(), td); it != std::sregex_iterator(); ++it, ++k)
    if (k < head.size()) out[head[k]] = strip_tags((*it)[1]);
  return out;
}

// Markers drawn in colour `color` (render_svg draws a marker series as <g fill="colour"> of circles).
std::size_t markers_of(const std::string& svg, const std::string& color) {
  std::size_t n = 0;
  const std::string open = "<g fill=\"" + color + "\">\n";
  for (std::size_t k = svg.find(open); k != std::string::npos; k = svg.find(open, k + 1))
    n += count(svg.substr(k, svg.find("</g>", k) - k), "<circle ");
  return n;
}

constexpr const char* kLiquefied = "#d62728";
constexpr const char* kPhaseTransformation = "#ff7f0e";
constexpr const char* kDilative = "#1f77b4";

const double kP0 = 400e3;  // p′0 of every synthetic test [Pa]

analysis::CslFit grading_line() {
  analysis::CslFit f;
  f.e_gamma = 0.90;
  f.lambda = 0.05;
  f.xi = 0.7;
  f.r2 = 0.99;
  f.n = 3;
  f.n_levels = 3;
  return f;
}

json size_json(double box_over_d_max, bool representative) {
  return {{"box_over_d_max", box_over_d_max}, {"box_over_d50", 2.2 * box_over_d_max}, {"representative", representative},
          {"rule", "shortest box side >= 5 d_max and >= 10 d50"}};
}

// A state record as grainlab writes it; psi and the line only when `with_csl`.
json state_json(const char* kind, double value, double e0, double d_r, bool with_csl) {
  json s = {{"target", {{"kind", kind}, {"value", value}}}, {"e0_target", e0 + 0.001}, {"e0", e0}, {"D_r", d_r}};
  if (!std::isnan(d_r))
    s["index_void_ratios"] = {{"e_min", 0.5}, {"e_max", 0.9}, {"e_min_end", "equilibrium"}, {"e_max_end", "settled"},
                              {"from_cache", true}, {"cache_file", "index/x.json"}, {"inputs", {{"spheres", 800}}}};
  else
    s["D_r"] = nullptr;
  if (with_csl) {
    const auto fit = grading_line();
    const std::vector<analysis::CslPoint> pts = {{100e3, fit(100e3), "a"}, {400e3, fit(400e3), "b"},
                                                 {1600e3, fit(1600e3), "c"}};
    s["e_cs_at_p0"] = fit(kP0);
    s["psi"] = fit.state_parameter(e0, kP0);
    s["csl"] = analysis::csl_json(fit, pts);
  } else {
    s["psi"] = nullptr;
  }
  return s;
}

// Five tests: grading g15 (Cu 1.5, with a CSL) phase transformation and liquefied; grading g30
// (Cu 3, no CSL) dilative (undersized specimen) and drained; and one older summary (Cu 2) with
// neither a state nor a size record.
const ReportSummary& state_report() {
  static const ReportSummary s = [] {
    using testing::SyntheticShape;
    const fs::path root = temp_root() / "state-study";
    const testing::SyntheticTest tests[] = {
        {1, 1.5, 0.800, false, 3000, 12, SyntheticShape::Default, state_json("relative_density", 0.42, 0.800, 0.415, true),
         size_json(6.1, true), "g15"},
        {2, 1.5, 0.850, false, 3000, 12, SyntheticShape::Liquefied, state_json("relative_density", 0.2, 0.850, 0.2, true),
         size_json(6.1, true), "g15"},
        {3, 3.0, 0.600, false, 3000, 12, SyntheticShape::Dilative, state_json("relative_density", 0.8, 0.600, 0.8, false),
         size_json(3.9, false), "g30"},
        {4, 3.0, 0.700, true, 3000, 12, SyntheticShape::Default, state_json("e0", 0.7, 0.700, 0.5, false),
         size_json(6.0, true), "g30"},
        {5, 2.0, 0.700, false, 3000, 12, SyntheticShape::Default, nullptr, nullptr, ""},
    };
    for (const auto& t : tests) testing::write_synthetic_run(root / fmt::format("test{}", t.index), t, 200 + t.index);
    // The study's record of a test whose state was out of reach (Cu 3, asked at e0 0.85 from
    // e_min 0.5 / e_max 0.9: D_r 0.125), a drained test of its cache (the CSL's) and an unfinished
    // run (run.json, no summary.json): the map marks the first where it was asked; the other
    // two are no tests of the study.
    json nr = state_json("relative_density", 0.125, 0.849, 0.125, false);
    nr["e0"] = nullptr;
    nr["D_r"] = nullptr;
    const json study = {{"schema", "grainlab.study/1"},
                        {"tests", {{{"name", "test6"}, {"status", "state_not_reached"}, {"cu", 3.0}, {"spheres", 800},
                                    {"state", nr}, {"error", "state not reached: ..."}}}}};
    std::ofstream(root / "study.json") << study.dump(1);
    testing::write_synthetic_run(root / "cache" / "csl-0123" / "g15-p100", tests[0], 300);
    testing::write_synthetic_run(root / "test9", tests[0], 309);
    fs::remove(root / "test9" / "summary.json");
    std::ofstream(root / "test9" / "run.json") << "{}";
    ReportOptions o;
    o.input = root;
    o.out_dir = temp_root() / "state-report";
    auto r = write_report(o);
    if (!r) ADD_FAILURE() << r.error().message;
    return r ? *r : ReportSummary{};
  }();
  return s;
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST(ReportState, SyntheticResponsesAreTheIntendedKinds) {
  const auto& s = state_report();
  ASSERT_EQ(s.runs.size(), 5u);
  const auto j = json::parse(slurp(s.dir / "results.json"));
  std::map<std::string, json> by;
  for (const auto& t : j["tests"]) by[t["name"].get<std::string>()] = t["specimen_state"];
  EXPECT_EQ(by["test1"]["undrained_response"], "phase transformation");
  EXPECT_EQ(by["test2"]["undrained_response"], "liquefied");
  EXPECT_EQ(by["test3"]["undrained_response"], "dilative");
  EXPECT_TRUE(by["test4"]["undrained_response"].is_null());  // drained
  EXPECT_EQ(by["test1"]["asked"], "D_r 0.42");
  EXPECT_NEAR(by["test1"]["D_r"].get<double>(), 0.415, 1e-12);
  EXPECT_TRUE(by["test3"]["psi"].is_null());
  EXPECT_EQ(by["test3"]["representative"], false);
  EXPECT_TRUE(by["test5"]["asked"].is_null());
  EXPECT_TRUE(by["test5"]["D_r"].is_null());
}

TEST(ReportState, StateMapOfRelativeDensityMarksEachUndrainedTestByResponse) {
  const auto& s = state_report();
  ASSERT_TRUE(has(s.figures, "state_cu.svg"));
  const std::string svg = slurp(s.dir / "state_cu.svg");
  // One marker per undrained test with D_r (tests 1–3; not the drained test 4 nor the old test 5).
  EXPECT_EQ(markers_of(svg, kPhaseTransformation), 1u);
  EXPECT_EQ(markers_of(svg, kLiquefied), 1u);
  EXPECT_EQ(markers_of(svg, kDilative), 1u);
  EXPECT_NE(svg.find(">phase transformation</text>"), std::string::npos);
  EXPECT_NE(svg.find(">liquefied</text>"), std::string::npos);
  EXPECT_NE(svg.find(">dilative</text>"), std::string::npos);
  // Labels: q_s on every point, q_pt only where found; MPa above 10 MPa (the dilative test, ≈15 MPa).
  const std::regex label("<text x=\"[0-9.]+\" y=\"[0-9.]+\" fill=\"(#[0-9a-f]{6})\">(q_s[^<]*)</text>");
  std::map<std::string, std::string> labels;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), label); it != std::sregex_iterator(); ++it)
    labels[(*it)[1]] = (*it)[2];
  ASSERT_EQ(labels.size(), 3u) << svg;
  EXPECT_TRUE(std::regex_match(labels[kPhaseTransformation], std::regex("q_s [0-9]+ kPa, q_pt [0-9]+ kPa")))
      << labels[kPhaseTransformation];
  EXPECT_TRUE(std::regex_match(labels[kLiquefied], std::regex("q_s [0-9]+ kPa"))) << labels[kLiquefied];
  EXPECT_EQ(labels[kDilative], "q_s 15 MPa");
  // The state out of reach, where it was asked (grey, with its own legend entry).
  EXPECT_EQ(markers_of(svg, "#7f7f7f"), 1u);
  EXPECT_NE(svg.find(">state not reached (asked)</text>"), std::string::npos);
}

TEST(ReportState, TheCacheAndUnfinishedRunsAreNotTestsOfTheStudy) {
  const auto& s = state_report();
  EXPECT_EQ(s.runs.size(), 5u);
  for (const auto& r : s.runs) {
    EXPECT_EQ(r.find("cache"), std::string::npos) << r;
    EXPECT_EQ(r.find("test9"), std::string::npos) << r;
  }
}

// The x positions of the markers of colour `color`.
std::vector<double> marker_x(const std::string& svg, const std::string& color) {
  std::vector<double> xs;
  const std::string open = "<g fill=\"" + color + "\">\n";
  const std::regex cx("<circle cx=\"([0-9.]+)\"");
  for (std::size_t k = svg.find(open); k != std::string::npos; k = svg.find(open, k + 1)) {
    const std::string g = svg.substr(k, svg.find("</g>", k) - k);
    for (auto it = std::sregex_iterator(g.begin(), g.end(), cx); it != std::sregex_iterator(); ++it)
      xs.push_back(std::stod((*it)[1]));
  }
  return xs;
}

TEST(ReportState, SeedsOfOneStateStandSideBySideWithOneLabel) {
  // Three seeds of one grading at one D_r (their realised Cu and D_r differ a little, as sampled
  // specimens' do): two phase transformations and one dilative; and one test at another D_r.
  using testing::SyntheticShape;
  const fs::path root = temp_root() / "seeds-study";
  const testing::SyntheticTest tests[] = {
      {1, 1.100, 0.70, false, 1100, 9, SyntheticShape::Default, state_json("relative_density", 0.3, 0.70, 0.296, false),
       size_json(8.8, true), "g11"},
      {2, 1.103, 0.70, false, 1100, 9, SyntheticShape::Dilative, state_json("relative_density", 0.3, 0.70, 0.299, false),
       size_json(8.8, true), "g11"},
      {3, 1.098, 0.70, false, 1100, 9, SyntheticShape::Default, state_json("relative_density", 0.3, 0.70, 0.297, false),
       size_json(8.8, true), "g11"},
      {4, 1.100, 0.68, false, 1100, 9, SyntheticShape::Dilative, state_json("relative_density", 0.42, 0.68, 0.417, false),
       size_json(8.8, true), "g11"},
  };
  for (const auto& t : tests) testing::write_synthetic_run(root / fmt::format("test{}", t.index), t, 400 + t.index);
  ReportOptions o;
  o.input = root;
  o.out_dir = temp_root() / "seeds-report";
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  const std::string svg = slurp(o.out_dir / "state_cu.svg");
  auto pt = marker_x(svg, kPhaseTransformation), dil = marker_x(svg, kDilative);
  ASSERT_EQ(pt.size(), 2u) << svg;
  ASSERT_EQ(dil.size(), 2u) << svg;
  // The group's three markers at three distinct x (not on top of each other).
  std::vector<double> xs = {pt[0], pt[1]};
  xs.insert(xs.end(), dil.begin(), dil.end());
  std::sort(xs.begin(), xs.end());
  std::size_t distinct = std::unique(xs.begin(), xs.end(), [](double a, double b) { return std::abs(a - b) < 1; }) - xs.begin();
  EXPECT_GE(distinct, 3u) << svg;
  // One label for the group (its q_pt: two found, one "–"), one for the single test.
  EXPECT_EQ(count(svg, ">3 tests: q_pt "), 1u) << svg;
  EXPECT_TRUE(std::regex_search(svg, std::regex(">3 tests: q_pt [0-9]+/[0-9]+/– kPa; q_s [^<]+<"))) << svg;
  EXPECT_EQ(count(svg, "tests: q_pt"), 1u);
  EXPECT_EQ(count(svg, ">q_s "), 1u);  // the D_r 0.42 test alone
}

TEST(ReportState, StateMapOfPsiOnlyForTestsOnAGradingWithALine) {
  const auto& s = state_report();
  ASSERT_TRUE(has(s.figures, "psi_cu.svg"));
  const std::string svg = slurp(s.dir / "psi_cu.svg");
  EXPECT_EQ(markers_of(svg, kPhaseTransformation), 1u);
  EXPECT_EQ(markers_of(svg, kLiquefied), 1u);
  EXPECT_EQ(markers_of(svg, kDilative), 0u);  // test 3 has no ψ
  EXPECT_EQ(svg.find(">dilative</text>"), std::string::npos);
  EXPECT_NE(svg.find(">ψ = 0 (on the critical state line)</text>"), std::string::npos);
}

TEST(ReportState, CriticalStateLineFigurePerGradingWithTheSpecimensPsi) {
  const auto& s = state_report();
  EXPECT_TRUE(has(s.figures, "csl_g15.svg"));
  EXPECT_FALSE(has(s.figures, "csl_g30.svg"));  // no line for that grading
  const std::string svg = slurp(s.dir / "csl_g15.svg");
  const auto fit = grading_line();
  // Each specimen's legend entry carries its ψ = e0 − e_cs(p′0) from the line of the record.
  for (auto [name, e0] : {std::pair{"test1", 0.800}, std::pair{"test2", 0.850}}) {
    const std::string entry =
        fmt::format(">{}: e0 = {:.3f}, p′0 = 400 kPa, ψ = {:+.3f}</text>", name, e0, fit.state_parameter(e0, kP0));
    EXPECT_NE(svg.find(entry), std::string::npos) << entry << "\n" << svg;
  }
  EXPECT_NE(svg.find(">critical states (3)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">CSL e_cs = 0.9000 − 0.05·(p′/101.325 kPa)^0.700"), std::string::npos);
  EXPECT_EQ(svg.find("test3"), std::string::npos);
}

TEST(ReportState, TableShowsTheStateOfEachSpecimen) {
  const auto& s = state_report();
  const std::string html = slurp(s.dir / "report.html");
  auto t1 = row_of(html, "table2", "test1");
  ASSERT_FALSE(t1.empty()) << html;
  EXPECT_EQ(t1["asked-for state"], "D_r 0.42 (e0 0.801)");
  EXPECT_EQ(t1["e0"], "0.800");
  EXPECT_EQ(t1["D_r"], "0.415");
  EXPECT_EQ(t1["ψ"], fmt::format("{:+.3f}", grading_line().state_parameter(0.8, kP0)));
  EXPECT_EQ(t1["box/d_max"], "6.1");
  EXPECT_EQ(t1["undrained response"], "phase transformation");
  EXPECT_NE(t1["first peak q [kPa]"], "");
  EXPECT_NE(t1["q_s [kPa]"], "");
  auto t3 = row_of(html, "table2", "test3");
  EXPECT_EQ(t3["box/d_max"], "3.9 *");  // below the size rule
  EXPECT_EQ(t3["ψ"], "–");
  EXPECT_EQ(t3["undrained response"], "dilative");
  EXPECT_NE(html.find("id=\"size-rule\">* below the size rule (shortest box side &gt;= 5 d_max and &gt;= 10 d50)"),
            std::string::npos);
  auto t4 = row_of(html, "table2", "test4");
  EXPECT_EQ(t4["asked-for state"], "e0 0.7");  // the e0 asked for is the target itself
  EXPECT_EQ(t4["undrained response"], "–");
  // The older summary: its e0 from /specimen/e0, dashes for what it does not record.
  auto t5 = row_of(html, "table2", "test5");
  EXPECT_EQ(t5["e0"], "0.700");
  for (const char* col : {"asked-for state", "D_r", "ψ", "box/d_max"}) EXPECT_EQ(t5[col], "–") << col;
  // Columns not duplicated: one e0 and one q_s column in the table.
  const std::string head = html.substr(html.find("<table id=\"table2\">"), 2000);
  EXPECT_EQ(count(head.substr(0, head.find("</tr>")), "<th>e0</th>"), 1u);
  EXPECT_EQ(html.find("NaN"), std::string::npos);
}

TEST(ReportState, OlderSummariesWithoutStateStillReport) {
  const fs::path root = temp_root() / "old-study";
  testing::write_synthetic_study(root);
  ReportOptions o;
  o.input = root;
  o.out_dir = temp_root() / "old-report";
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(has(r->figures, "state_cu.svg"));
  EXPECT_FALSE(has(r->figures, "psi_cu.svg"));
  EXPECT_TRUE(has(r->skipped, "psi_cu.svg: no test has a state parameter (no critical state line)"));
  EXPECT_TRUE(has(r->skipped,
                  "state_cu.svg: no undrained test has a relative density (no index void ratios in its state record)"));
  EXPECT_TRUE(has(r->skipped, "csl_<grading>.svg: no summary.json has /specimen/state/csl"));
  const std::string html = slurp(r->dir / "report.html");
  for (const char* test : {"test1", "test2", "test3", "test4", "test5"}) {
    auto row = row_of(html, "table2", test);
    ASSERT_FALSE(row.empty()) << test;
    for (const char* col : {"asked-for state", "D_r", "ψ", "box/d_max"}) EXPECT_EQ(row[col], "–") << test << " " << col;
    EXPECT_NE(row["e0"], "–") << test;
  }
  EXPECT_EQ(html.find("id=\"size-rule\""), std::string::npos);
  // First peak: none for the monotone narrow gradings, a value for Cu = 2.5 and 5.
  EXPECT_EQ(row_of(html, "table2", "test3")["first peak q [kPa]"], "none");
  EXPECT_NE(row_of(html, "table2", "test5")["first peak q [kPa]"], "none");
}

}  // namespace
}  // namespace grainlab::report
