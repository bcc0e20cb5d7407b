// grainlab report on a synthetic study folder; the HTML opened in headless Chromium.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "report/report.hpp"
#include "synthetic_study.hpp"

namespace grainlab::report {
namespace {
namespace fs = std::filesystem;

fs::path temp_root() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / fmt::format("grainlab-report-{}", ::getpid());
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// Remove the temporary folder when the test program ends (the report test keeps its browser
// artifacts in the build folder, not here).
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

const std::vector<std::string> kExpectedFigures = {"q_eps.svg", "q_p.svg", "du_eps.svg", "ev_eps.svg", "d2w_eps.svg",
                                                   "qs_cu.svg", "qpt_cu.svg", "grading.svg", "emax_emin_cu.svg"};

const ReportSummary& study_report() {
  static const ReportSummary s = [] {
    testing::write_synthetic_study(temp_root() / "study");
    ReportOptions o;
    o.input = temp_root() / "study";
    o.out_dir = temp_root() / "study-report";
    auto r = write_report(o);
    if (!r) ADD_FAILURE() << r.error().message;
    return r ? *r : ReportSummary{};
  }();
  return s;
}

TEST(Report, WritesEveryFigureAndASelfContainedHtml) {
  const auto& s = study_report();
  ASSERT_EQ(s.runs.size(), 5u);
  EXPECT_EQ(s.figures, kExpectedFigures);
  const std::string html = slurp(s.dir / "report.html");
  for (const auto& f : kExpectedFigures) {
    EXPECT_TRUE(fs::exists(s.dir / f)) << f;
    EXPECT_NE(html.find("id=\"fig-" + fs::path(f).stem().string() + "\""), std::string::npos) << f;
  }
  EXPECT_EQ(count(html, "<svg"), kExpectedFigures.size());
  // Self-contained: no external resource of any kind.
  EXPECT_EQ(html.find("src=\""), std::string::npos);
  EXPECT_EQ(html.find("href=\""), std::string::npos);
  EXPECT_EQ(html.find("NaN"), std::string::npos);
  // Table 2 as run: one row per test, with the box and sphere count from summary.json.
  EXPECT_NE(html.find("<td>12×12×12</td><td>2429</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>16×16×16</td><td>18122</td>"), std::string::npos);
  // Fits of q_s and q_pt versus Cu were made (4 undrained tests, 3+ distinct Cu).
  const auto j = nlohmann::json::parse(slurp(s.dir / "results.json"));
  EXPECT_EQ(j["fits"]["q_s_kPa"]["status"], "ok");
  EXPECT_EQ(j["fits"]["q_pt_kPa"]["status"], "ok");
  EXPECT_EQ(j["fits"]["e_max"]["status"], "ok");
  // Instability onset: never for Cu = 1.1 and 1.4, at the first peak (1–3 %) for Cu = 2.5 and 5.
  for (const auto& t : j["tests"]) {
    const double cu = t["cu"].get<double>();
    if (t["loading"] != "CIUC") continue;
    if (cu < 2) {
      EXPECT_EQ(t["instability_onset"]["status"], "none") << cu;
    } else {
      ASSERT_EQ(t["instability_onset"]["status"], "found") << cu;
      EXPECT_GT(t["instability_onset"]["eps_a"].get<double>(), 0.01);
      EXPECT_LT(t["instability_onset"]["eps_a"].get<double>(), 0.03);
    }
  }
  // The synthetic e_max = 0.55 + 0.45·exp(−0.35·Cu) is recovered from the summaries.
  EXPECT_NEAR(j["fits"]["e_max"]["c"].get<double>(), 0.35, 1e-4);
}

// The colour of a test's legend entry in an SVG figure: the stroke of the legend line drawn
// just before its name.
std::string legend_colour(const std::string& svg, const std::string& name) {
  const std::size_t at = svg.rfind(">" + name + "</text>");
  if (at == std::string::npos) return "absent";
  const std::size_t line = svg.rfind("<line", at);
  const std::size_t k = svg.find("stroke=\"", line);
  if (line == std::string::npos || k == std::string::npos || k > at) return "none";
  return svg.substr(k + 8, svg.find('"', k + 8) - k - 8);
}

TEST(Report, OneColourPerTestMpaAboveTenAndTheAnalysisPointsMarked) {
  // A drained test first, so that an undrained test is series 2 of q–ε_a but series 1 of Δu–ε_a:
  // with colours by series it would change colour between the two figures.
  const fs::path root = temp_root() / "colours";
  testing::write_synthetic_run(root / "test1", {1, 1.1, 0.691, true, 2429, 12}, 11);
  testing::write_synthetic_run(root / "test2", {2, 2.5, 0.539, false, 2429, 12}, 12);
  testing::write_synthetic_run(root / "test3", {3, 1.4, 0.635, false, 2429, 12, testing::SyntheticShape::Dilative}, 13);
  ReportOptions o;
  o.input = root;
  o.out_dir = temp_root() / "colours-report";
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  const std::string q_eps = slurp(r->dir / "q_eps.svg"), du = slurp(r->dir / "du_eps.svg"),
                    q_p = slurp(r->dir / "q_p.svg");
  for (const std::string name : {"test2 (Cu = 2.5, CIUC)", "test3 (Cu = 1.4, CIUC)"}) {
    const std::string c = legend_colour(q_eps, name);
    EXPECT_EQ(c.front(), '#') << name << ": " << c;
    EXPECT_EQ(legend_colour(du, name), c) << name;
    EXPECT_EQ(legend_colour(q_p, name), c) << name;
  }
  // Test 3 dilates to 15 MPa: the stress axes are in MPa.
  EXPECT_NE(q_eps.find("deviator stress q [MPa]"), std::string::npos);
  EXPECT_NE(q_p.find("mean effective stress p′ [MPa]"), std::string::npos);
  // The phase transformation of test 2 and the first peaks are marked, with a legend entry each.
  EXPECT_NE(q_p.find(">phase transformation</text>"), std::string::npos);
  EXPECT_NE(q_eps.find(">first peak</text>"), std::string::npos);
  // The box column gives edge lengths in mm.
  EXPECT_NE(slurp(r->dir / "report.html").find("box edges [mm]"), std::string::npos);
}

TEST(Report, NeverOverwrites) {
  const auto& s = study_report();
  ReportOptions o;
  o.input = temp_root() / "study";
  o.out_dir = s.dir;
  auto again = write_report(o);
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("already exists"), std::string::npos);
  auto none = write_report(ReportOptions{temp_root() / "nothing-here", {}, {}});
  EXPECT_FALSE(none);
}

TEST(Report, SingleRunFolder) {
  ReportOptions o;
  o.input = temp_root() / "study" / "test4";
  study_report();
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->runs.size(), 1u);
  EXPECT_EQ(r->dir, o.input / "report");
}

// The provenance table reads summary.json's numerics record of schema /2 and the older /1 (the
// same settings under dt_s, density_scaling and the law's keys at the top) to the same row.
TEST(Report, ProvenanceTableReadsBothSummarySchemas) {
  study_report();
  const fs::path dir = temp_root() / "schema1", dir2 = temp_root() / "schema2";
  for (const auto& d : {dir, dir2}) {
    fs::create_directories(d);
    fs::copy(temp_root() / "study" / "test4", d / "test4", fs::copy_options::recursive);
  }
  nlohmann::json j = nlohmann::json::parse(slurp(dir / "test4" / "summary.json"));
  j["schema"] = "grainlab.summary/1";
  j["numerics"] = {{"dt_s", 8e-8}, {"damping", 0.628}, {"kn_N_per_m", 3e7}, {"ks_N_per_m", 1e7}, {"mu", 0.453},
                   {"density_scaling", 1.0}, {"mass_scaling", false}, {"seed", j["numerics"]["seed"]},
                   {"max_inertial_number", 4e-4}};
  std::ofstream(dir / "test4" / "summary.json") << j.dump(2);
  auto row = [](const fs::path& run) {
    ReportOptions o;
    o.input = run;
    auto r = write_report(o);
    EXPECT_TRUE(r) << r.error().message;
    const std::string html = slurp(run / "report" / "report.html");
    const auto table = html.find("<table id=\"provenance\">");
    const auto start = html.find("<tr><td", table);
    return html.substr(start, html.find("</tr>", start) - start);
  };
  const std::string old_row = row(dir / "test4"), new_row = row(dir2 / "test4");
  EXPECT_NE(old_row.find("<td>8.000e-08</td><td>0.628</td><td>3e+07</td><td>1e+07</td><td>0.453</td><td>1</td>"),
            std::string::npos)
      << old_row;
  // The rows differ in the folder only.
  EXPECT_EQ(old_row.substr(old_row.find("</td><td class=\"l\">", old_row.find(dir.string()))),
            new_row.substr(new_row.find("</td><td class=\"l\">", new_row.find(dir2.string()))));
}

// A sweep's tests (summary.json study.sweep) are drawn and fitted against Cu one group per value
// of the swept keys other than Cu and the loading: here one curve per D_r.
TEST(Report, SweptTestsGroupedByTheirValuesOtherThanCu) {
  const fs::path dir = temp_root() / "sweep";
  int index = 0;
  for (double dr : {0.3, 0.6})
    for (double cu : {1.1, 2.5, 5.0}) {
      ++index;
      const fs::path run = dir / fmt::format("t{}", index);
      testing::write_synthetic_run(run, {index, cu, 0.7 - 0.2 * dr, false, 1000, 10}, 7 + index);
      nlohmann::json j = nlohmann::json::parse(slurp(run / "summary.json"));
      j["study"] = {{"study", "sw"}, {"sweep", {{"cu", cu}, {"relative_density", dr}, {"loading", "CIUC"}}}};
      std::ofstream(run / "summary.json") << j.dump(2);
    }
  ReportOptions o;
  o.input = dir;
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  const auto j = nlohmann::json::parse(slurp(r->dir / "results.json"));
  ASSERT_TRUE(j["fits"]["q_s_kPa"].contains("relative_density = 0.3")) << j["fits"].dump();
  ASSERT_TRUE(j["fits"]["q_s_kPa"].contains("relative_density = 0.6")) << j["fits"].dump();
  EXPECT_EQ(j["fits"]["q_s_kPa"]["relative_density = 0.3"]["n"], 3);
  const std::string svg = slurp(r->dir / "qs_cu.svg");
  EXPECT_NE(svg.find("relative_density = 0.3"), std::string::npos);
  EXPECT_NE(svg.find("relative_density = 0.6"), std::string::npos);
  const std::string html = slurp(r->dir / "report.html");
  EXPECT_NE(html.find("q_s_kPa [relative_density = 0.6]"), std::string::npos);
  EXPECT_EQ(sweep_group({{"cu", 1.4}, {"loading", "CIUC"}}), "");
  EXPECT_EQ(sweep_group({{"grading.cu", 1.4}, {"test.p0_kPa", 100}, {"relative_density", 0.42}}),
            "relative_density = 0.42, test.p0_kPa = 100");
}

TEST(Report, PngFiguresWhenAsked) {
  if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "rsvg-convert is not installed (Debian package 'librsvg2-bin'): PNG check skipped";
  study_report();
  ReportOptions o;
  o.input = temp_root() / "study" / "test5";
  o.out_dir = temp_root() / "png-report";
  o.png = true;
  auto r = write_report(o);
  ASSERT_TRUE(r) << r.error().message;
  std::size_t pngs = 0;
  for (const auto& f : r->figures) {
    if (fs::path(f).extension() != ".png") continue;
    ++pngs;
    const std::string head = slurp(r->dir / f).substr(0, 8);
    EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8)) << f;
    EXPECT_TRUE(fs::exists(r->dir / fs::path(f).replace_extension(".svg"))) << f;
  }
  EXPECT_GE(pngs, 4u);
}

std::string find_chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = fmt::format("command -v {} >/dev/null 2>&1", name);
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return {};
}

TEST(Report, RendersInHeadlessChromiumWithoutConsoleErrors) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium'): browser check skipped";
  const auto& s = study_report();
  ASSERT_FALSE(s.dir.empty());
  const fs::path html = fs::absolute(s.dir / "report.html");
  const fs::path art = GRAINLAB_TEST_ARTIFACTS;
  fs::create_directories(art);
  const fs::path profile = temp_root() / "chromium-profile";
  const std::string flags = fmt::format(
      "--headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update "
      "--no-first-run --disable-sync --disable-quic --user-data-dir={} --enable-logging=stderr --v=0",
      profile.string());
  const fs::path dom = art / "report_dom.html", log1 = art / "chromium_dom.log", log2 = art / "chromium_shot.log";
  const fs::path shot = art / "report_screenshot.png";
  fs::remove(shot);
  const int rc1 = std::system(fmt::format("timeout 120 {} {} --dump-dom 'file://{}' > '{}' 2> '{}'", chromium, flags,
                                          html.string(), dom.string(), log1.string()).c_str());
  ASSERT_EQ(rc1, 0) << "chromium --dump-dom failed; see " << log1;
  const int rc2 = std::system(fmt::format("timeout 120 {} {} --window-size=1400,4200 --screenshot='{}' 'file://{}' 2> '{}'",
                                          chromium, flags, shot.string(), html.string(), log2.string()).c_str());
  ASSERT_EQ(rc2, 0) << "chromium --screenshot failed; see " << log2;
  const std::string d = slurp(dom);
  for (const auto& f : kExpectedFigures)
    EXPECT_NE(d.find("id=\"fig-" + fs::path(f).stem().string() + "\""), std::string::npos) << f << " missing in the DOM";
  EXPECT_EQ(count(d, "<svg"), kExpectedFigures.size());
  // Console messages (errors included) are logged as "CONSOLE(" lines; the report has no script,
  // so any is unexpected. Resource load failures are logged too.
  for (const fs::path& log : {log1, log2}) {
    const std::string l = slurp(log);
    EXPECT_EQ(l.find("CONSOLE"), std::string::npos) << l;
    EXPECT_EQ(l.find("Failed to load"), std::string::npos) << l;
    EXPECT_EQ(l.find("net::ERR_"), std::string::npos) << l;
  }
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 50'000u) << "screenshot suspiciously small";
  std::cerr << "screenshot kept at " << shot << "\n";
}

}  // namespace
}  // namespace grainlab::report
