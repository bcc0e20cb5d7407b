// Readers of lab files and of grainlab's own history.csv / summary.json.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/scratch.hpp"
#include "labdata/history.hpp"

namespace grainlab::labdata {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The process's scratch folder, removed at exit (tests/support/scratch.hpp).
fs::path temp_dir() { return test::scratch_dir("labdata"); }

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

ColumnMap reduced_map() {
  ColumnMap m;
  EXPECT_TRUE(apply_mapping(m, "eps_a=Axial strain"));
  EXPECT_TRUE(apply_mapping(m, "q=Deviator"));
  EXPECT_TRUE(apply_mapping(m, "p=p'"));
  return m;
}

TEST(LabCsv, ReducedColumnsWithUnitsFromTheHeader) {
  const auto p = write("a.csv",
                       "# lab export\nAxial strain (%),Deviator (kPa),p' (kPa)\n0,0,400\n1.0,150,380\n2.0,210,350\n3,220,340\n");
  auto r = read_lab_csv(p, reduced_map());
  ASSERT_TRUE(r) << r.error().message;
  const auto& c = r->curve;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_DOUBLE_EQ(c.eps_a[1], 0.01);
  EXPECT_DOUBLE_EQ(c.q[2], 210e3);
  EXPECT_DOUBLE_EQ(c.p[3], 340e3);
  EXPECT_EQ(c.loading, analysis::Loading::Undrained);  // no eps_v: constant volume
}

TEST(LabCsv, BadNumberNamesFileLineAndColumn) {
  const auto p = write("bad.csv", "Axial strain (%),Deviator (kPa),p' (kPa)\n0,0,400\n1,1x5,380\n2,3,4\n");
  auto r = read_lab_csv(p, reduced_map());
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr(p.string() + ":3: column 2 ('Deviator (kPa)')"));
  EXPECT_THAT(r.error().message, HasSubstr("'1x5'"));
}

TEST(LabCsv, MissingColumnIsNamed) {
  const auto p = write("miss.csv", "Axial strain (%),q (kPa)\n0,0\n1,1\n2,2\n");
  auto r = read_lab_csv(p, reduced_map());
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("missing column 'Deviator'"));
  EXPECT_THAT(r.error().message, HasSubstr("'q (kPa)'"));
}

TEST(LabCsv, RowsWithGapsAreReportedNotSilentlyDropped) {
  const auto p = write("gaps.csv", "Axial strain (%),Deviator (kPa),p' (kPa)\n0,0,400\n1,,380\n2,200,\n3,220,340\n4,230,330\n");
  auto r = read_lab_csv(p, reduced_map());
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->curve.size(), 3u);
  std::string all;
  for (const auto& w : r->warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr(p.string() + ":3: empty 'Deviator (kPa)' (column 2): row skipped"));
  EXPECT_THAT(all, HasSubstr(p.string() + ":4: empty 'p' (kPa)' (column 3): row skipped"));
}

TEST(LabCsv, TooManyFieldsAndUnterminatedQuote) {
  auto r = read_lab_csv(write("wide.csv", "Axial strain,Deviator,p'\n0,0,400\n1,2,3,4\n"), reduced_map());
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("wide.csv:3: 4 fields, but the header (line 1) has 3 columns"));
  auto q = read_lab_csv(write("quote.csv", "Axial strain,Deviator,p'\n0,0,400\n1,\"2,3\n"), reduced_map());
  ASSERT_FALSE(q);
  EXPECT_THAT(q.error().message, HasSubstr("quote.csv:3:3: unterminated quoted field"));
}

TEST(LabCsv, TsvWithPorePressureAndCellPressure) {
  ColumnMap m;
  for (auto kv : {"eps_a=ea", "q=q", "u=u", "cell=cell", "strain_unit=fraction", "stress_unit=kPa"})
    ASSERT_TRUE(apply_mapping(m, kv));
  const auto p = write("b.tsv", "ea\tq\tu\tcell\n0\t0\t100\t500\n0.01\t90\t160\t500\n0.02\t120\t190\t500\n");
  auto r = read_lab_csv(p, m);
  ASSERT_TRUE(r) << r.error().message;
  // p' = cell − u + q/3; Δu = u − u0.
  EXPECT_NEAR(r->curve.p[1], (500 - 160 + 30) * 1e3, 1e-6);
  EXPECT_NEAR(r->curve.du[2], 90e3, 1e-6);
  EXPECT_NEAR(r->curve.initial_p(), 400e3, 1e-6);
}

TEST(LabCsv, NoWayToFormPIsAnError) {
  ColumnMap m;
  ASSERT_TRUE(apply_mapping(m, "eps_a=ea"));
  ASSERT_TRUE(apply_mapping(m, "q=q"));
  auto r = read_lab_csv(write("nop.csv", "ea,q\n0,0\n1,1\n2,2\n"), m);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("p' cannot be formed"));
  EXPECT_FALSE(apply_mapping(m, "colour=red"));
}

TEST(LabCsv, RawReadingsWithAreaCorrection) {
  // Undrained cylinder H0 = 200 mm, D0 = 100 mm; a prescribed q(ε_a) gives F = q·A0/(1 − ε_a).
  const double H0 = 0.2, D0 = 0.1, A0 = M_PI * D0 * D0 / 4;
  std::string text = "Load (kN),Disp (mm),Cell (kPa),Pore (kPa)\n";
  std::vector<double> eps, qs;
  for (int i = 0; i <= 20; ++i) {
    const double ea = 0.01 * i, q = 300e3 * ea / (0.02 + ea);
    const double F = q * A0 / (1 - ea) + 50.0;  // 50 N seating load, removed by zero_load
    text += fmt::format("{:.12g},{:.12g},{},{:.12g}\n", F / 1e3, ea * H0 * 1e3, 600, 200 + 50 * i / 20.0);
    eps.push_back(ea);
    qs.push_back(q);
  }
  ColumnMap m;
  for (auto kv : {"raw=true", "load=Load", "disp=Disp", "cell=Cell", "u=Pore", "h0_mm=200", "d0_mm=100"})
    ASSERT_TRUE(apply_mapping(m, kv));
  auto r = read_lab_csv(write("raw.csv", text), m);
  ASSERT_TRUE(r) << r.error().message;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    EXPECT_NEAR(r->curve.eps_a[i], eps[i], 1e-12);
    EXPECT_NEAR(r->curve.q[i], qs[i], 1e-6 * 300e3);
    EXPECT_NEAR(r->curve.p[i], 600e3 - (200e3 + 50e3 * i / 20.0) + qs[i] / 3, 1e-6 * 300e3);
  }
  ColumnMap no_size = m;
  no_size.h0 = analysis::nan;
  auto bad = read_lab_csv(write("raw.csv", text), no_size);
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("h0_mm"));
}

TEST(Mapping, TomlFileAndUnknownKey) {
  const auto good = write("map.toml",
                          "loading = \"CIUC\"\n[columns]\neps_a = \"Axial strain\"\nq = \"Deviator\"\np = \"p'\"\n"
                          "[specimen]\ncu = 2.5\ne0 = 0.539\n");
  auto m = read_mapping_file(good);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->eps_a, "Axial strain");
  EXPECT_DOUBLE_EQ(m->cu, 2.5);
  EXPECT_EQ(m->loading, analysis::Loading::Undrained);
  const auto bad = write("badmap.toml", "[columns]\neps_a = \"x\"\nqq = \"y\"\n");
  auto b = read_mapping_file(bad);
  ASSERT_FALSE(b);
  EXPECT_THAT(b.error().message, HasSubstr("badmap.toml:3: unknown mapping key 'qq'"));
}

std::string gds_text(bool with_gap = false) {
  std::string s =
      "\"Test Name\",\"glass balls Cu 2.5\"\n\"Initial Height (mm)\",\"200\"\n\"Initial Diameter (mm)\",\"100\"\n"
      "\"Start of Repeated Data\"\n"
      "\"Stage Number\",\"Time since start of test (s)\",\"Radial Pressure (kPa)\",\"Back Pressure (kPa)\","
      "\"Pore Pressure (kPa)\",\"Axial Displacement (mm)\",\"Axial Strain (%)\",\"Deviator Stress (kPa)\","
      "\"Eff. Cambridge p' (kPa)\",\"Load Cell (kN)\"\n";
  // Stage 1: consolidation (strain grows to 1 %). Stage 2: undrained shear from 1 % strain.
  for (int i = 0; i < 5; ++i)
    s += fmt::format("1,{},{},200,200,{},{},0,400,0\n", 10 * i, 600, 0.5 * i, 0.25 * i);
  const double A0 = M_PI * 0.1 * 0.1 / 4;
  for (int i = 0; i <= 40; ++i) {
    const double ea_total = 0.01 + 0.005 * i;            // fraction since the start of the test
    const double ea = (ea_total - 0.01) / (1 - 0.01);    // since the start of shear
    const double q = 300 * ea / (0.02 + ea);             // kPa
    const double u = 200 + 100 * ea / (0.05 + ea);
    const double F = q * 1e3 * A0 * (1 - 0.01) / (1 - ea_total) / 1e3;  // kN, area corrected
    if (with_gap && i == 7) {
      s += fmt::format("2,{},{},200,{},{},{},,,{}\n", 100 + i, 600, u, ea_total * 200, ea_total * 100, F);
      continue;
    }
    s += fmt::format("2,{},600,200,{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", 100 + i, u, ea_total * 200,
                     ea_total * 100, q, 600 - u + q / 3, F);
  }
  return s;
}

TEST(Gdslab, ReadsTheLastStageByDefault) {
  auto r = parse_gdslab(gds_text(), "t.gds");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->stages, (std::vector<int>{1, 2}));
  EXPECT_EQ(r->stage, 2);
  EXPECT_EQ(r->header.at("Test Name"), "glass balls Cu 2.5");
  const auto& c = r->curve;
  ASSERT_EQ(c.size(), 41u);
  EXPECT_NEAR(c.eps_a[0], 0, 1e-15);
  EXPECT_NEAR(c.eps_a[10], 0.05 / 0.99, 1e-12);  // re-zeroed at the start of the stage
  EXPECT_NEAR(c.p[0], 400e3, 1e-6);
  EXPECT_NEAR(c.du[40], 100e3 * (0.2 / 0.99) / (0.05 + 0.2 / 0.99), 1e-3);
  EXPECT_EQ(c.loading, analysis::Loading::Undrained);
}

TEST(Gdslab, StageChoiceAndMissingStage) {
  GdsOptions o;
  o.stage = 1;
  auto r = parse_gdslab(gds_text(), "t.gds", o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->curve.size(), 5u);
  o.stage = 3;
  auto bad = parse_gdslab(gds_text(), "t.gds", o);
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("no stage 3 (stages present: 1, 2)"));
}

TEST(Gdslab, RawModeUsesHeaderDimensions) {
  GdsOptions o;
  o.raw = true;
  o.h0 = 0.2 * 0.99;  // height at the start of shear
  auto r = parse_gdslab(gds_text(), "t.gds", o);
  ASSERT_TRUE(r) << r.error().message;
  auto reduced = parse_gdslab(gds_text(), "t.gds");
  ASSERT_TRUE(reduced);
  for (std::size_t i = 0; i < r->curve.size(); ++i) {
    EXPECT_NEAR(r->curve.eps_a[i], reduced->curve.eps_a[i], 1e-9);
    EXPECT_NEAR(r->curve.q[i], reduced->curve.q[i], 1e-6 * 300e3) << i;
  }
}

TEST(Gdslab, GapsReportedAndBadFilesNamed) {
  auto r = parse_gdslab(gds_text(true), "g.gds");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->curve.size(), 40u);
  std::string all;
  for (const auto& w : r->warnings) all += w;
  EXPECT_THAT(all, HasSubstr("g.gds:18: empty 'Deviator Stress (kPa)' (column 8), 'Eff. Cambridge p' (kPa)' (column 9)"));
  auto none = parse_gdslab("\"a\",\"b\"\n1,2\n", "n.gds");
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().message, HasSubstr("Start of Repeated Data"));
  std::string t = gds_text();
  t.replace(t.find("\"Deviator Stress (kPa)\""), 23, "\"Deviator (kPa)\"");
  auto miss = parse_gdslab(t, "m.gds");
  ASSERT_FALSE(miss);
  EXPECT_THAT(miss.error().message, HasSubstr("m.gds:5: missing column 'Deviator Stress'"));
}

// ---- Windows exports: CRLF, BOM, quoted numbers, trailing separators --------------------------

// The shipped example mapping (examples/lab/mapping.toml): [units] strain_unit = "%",
// stress_unit = "kPa".
ColumnMap example_mapping() {
  auto m = read_mapping_file(fs::path(GRAINLAB_SOURCE_DIR) / "examples" / "lab" / "mapping.toml");
  EXPECT_TRUE(m) << m.error().message;
  return m ? *m : ColumnMap{};
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The variants a Windows program writes of the same LF file.
struct Variant {
  bool crlf = false, bom = false, quote_all = false, trailing_sep = false;
};

std::string windows_variant(const std::string& lf, const Variant& v, char sep = ',') {
  std::string out = v.bom ? "\xEF\xBB\xBF" : "";
  std::size_t pos = 0;
  while (pos < lf.size()) {
    std::size_t nl = lf.find('\n', pos);
    if (nl == std::string::npos) nl = lf.size();
    std::string line = lf.substr(pos, nl - pos);
    pos = nl + 1;
    if (v.quote_all && !line.empty() && line[0] != '#') {
      // Quote every field that is not quoted yet (the fields here hold no separator).
      std::string q;
      std::size_t a = 0;
      while (true) {
        const std::size_t b = line.find(sep, a);
        std::string f = line.substr(a, b == std::string::npos ? std::string::npos : b - a);
        q += (f.size() >= 2 && f.front() == '"' && f.back() == '"') ? f : "\"" + f + "\"";
        if (b == std::string::npos) break;
        q += sep;
        a = b + 1;
      }
      line = q;
    }
    if (v.trailing_sep && !line.empty()) line += sep;
    out += line + (v.crlf ? "\r\n" : "\n");
  }
  return out;
}

::testing::AssertionResult same_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << what << ": " << a.size() << " vs " << b.size() << " values";
  if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) != 0)
    return ::testing::AssertionFailure() << what << ": values differ";
  return ::testing::AssertionSuccess();
}

void expect_same_curve(const LabRead& a, const LabRead& b) {
  EXPECT_TRUE(same_bits(a.curve.eps_a, b.curve.eps_a, "eps_a"));
  EXPECT_TRUE(same_bits(a.curve.eps_v, b.curve.eps_v, "eps_v"));
  EXPECT_TRUE(same_bits(a.curve.q, b.curve.q, "q"));
  EXPECT_TRUE(same_bits(a.curve.p, b.curve.p, "p"));
  EXPECT_TRUE(same_bits(a.curve.du, b.curve.du, "du"));
  EXPECT_TRUE(same_bits(a.curve.e, b.curve.e, "e"));
  EXPECT_TRUE(same_bits({a.curve.p0, a.curve.e0, a.curve.cu}, {b.curve.p0, b.curve.e0, b.curve.cu}, "p0, e0, cu"));
  EXPECT_EQ(a.curve.loading, b.curve.loading);
  EXPECT_EQ(a.curve.name, b.curve.name);
  EXPECT_EQ(a.warnings, b.warnings);
}

std::vector<std::pair<std::string, Variant>> windows_variants() {
  return {{"CRLF", {true, false, false, false}},         {"BOM", {false, true, false, false}},
          {"quoted", {false, false, true, false}},       {"trailing separators", {false, false, false, true}},
          {"CRLF + quoted", {true, false, true, false}}, {"all four", {true, true, true, true}}};
}

TEST(Gdslab, WindowsExportReadsExactlyAsItsLfTwin) {
  const fs::path example = fs::path(GRAINLAB_SOURCE_DIR) / "examples" / "lab" / "synthetic_gdslab.csv";
  const std::string lf = read_file(example);
  ASSERT_EQ(lf.find('\r'), std::string::npos) << "the example is expected to be an LF file";
  for (bool raw : {false, true}) {
    GdsOptions o;
    o.raw = raw;
    auto twin = parse_gdslab(lf, "synthetic_gdslab.csv", o);
    ASSERT_TRUE(twin) << twin.error().message;
    for (const auto& [name, v] : windows_variants()) {
      SCOPED_TRACE(name + (raw ? " (raw)" : " (reduced)"));
      const std::string text = windows_variant(lf, v);
      EXPECT_TRUE(looks_like_gdslab(text));
      auto r = parse_gdslab(text, "synthetic_gdslab.csv", o);
      ASSERT_TRUE(r) << r.error().message;
      expect_same_curve(*r, *twin);
      EXPECT_EQ(r->header, twin->header);
      EXPECT_EQ(r->stages, twin->stages);
      EXPECT_EQ(r->stage, twin->stage);
    }
  }
  // Through the file reader and the format detection too.
  InputOptions io;
  auto from_file = read_test(write("win/synthetic_gdslab.csv", windows_variant(lf, {true, true, true, true})), io);
  ASSERT_TRUE(from_file) << from_file.error().message;
  auto twin_file = read_test(write("lf/synthetic_gdslab.csv", lf), io);
  ASSERT_TRUE(twin_file) << twin_file.error().message;
  EXPECT_TRUE(same_bits(from_file->read.curve.q, twin_file->read.curve.q, "q"));
  EXPECT_TRUE(same_bits(from_file->read.curve.p, twin_file->read.curve.p, "p"));
}

TEST(LabCsv, WindowsExportReadsExactlyAsItsLfTwin) {
  const std::string lf =
      "# lab export\nAxial strain (%),Deviator stress (kPa),Pore pressure (kPa),Cell pressure (kPa)\n"
      "0,0,100,500\n0.5,80.25,140.5,500\n1.0,150,160,500\n1.5,,175,500\n2.0,210.125,190,500\n3,220,200,500\n";
  for (char sep : {',', ';', '\t'}) {
    std::string lfs = lf;
    if (sep != ',')
      for (char& ch : lfs)
        if (ch == ',') ch = sep;
    auto twin = parse_lab_csv(lfs, "lab.csv", example_mapping());
    ASSERT_TRUE(twin) << twin.error().message;
    for (const auto& [name, v] : windows_variants()) {
      SCOPED_TRACE(name + " sep " + std::string(1, sep == '\t' ? 'T' : sep));
      auto r = parse_lab_csv(windows_variant(lfs, v, sep), "lab.csv", example_mapping());
      ASSERT_TRUE(r) << r.error().message;
      expect_same_curve(*r, *twin);
    }
  }
}

// ---- Binary input ---------------------------------------------------------------------------

// True when the text holds nothing a terminal would act on: no control bytes but LF and tab, no
// byte outside valid UTF-8.
bool terminal_safe(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) return false;
    if (c >= 0x80) {
      std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
      if (n == 0 || i + n > s.size()) return false;
      for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
      if (c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) return false;  // C1 control
      i += n - 1;
    }
  }
  return true;
}

TEST(LabCsv, BinaryFileIsRefusedWithoutEchoingIt) {
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0N \0\0N \b\0\0\0\0\x1b[2J", 33);
  for (const auto& [text, at] : {std::pair{png, 7}, std::pair{std::string("eps_a,q,p\n0,0,1\n1,\x1b[31m2,3\n"), 19}}) {
    auto r = parse_lab_csv(text, "scan.csv", reduced_map());
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error().message, HasSubstr(fmt::format("scan.csv: binary data at byte {}", at)));
    EXPECT_THAT(r.error().message, HasSubstr("expected delimited text"));
    EXPECT_TRUE(terminal_safe(r.error().message)) << r.error().message;
    auto g = parse_gdslab(text, "scan.gds");
    ASSERT_FALSE(g);
    EXPECT_TRUE(terminal_safe(g.error().message)) << g.error().message;
  }
  auto u16 = parse_lab_csv(std::string("\xFF\xFE"
                                       "e\0p\0s\0",
                                       8),
                           "u16.csv", reduced_map());
  ASSERT_FALSE(u16);
  EXPECT_THAT(u16.error().message, HasSubstr("u16.csv: UTF-16 text"));
  // Text that is not UTF-8 (a Latin-1 'µ') reaches messages escaped.
  auto latin = parse_lab_csv(
      "Axial strain (%),Deviator (kPa),p' (kPa)\n0,0,400\n1,1\xB5"
      "5,380\n2,3,4\n",
      "l.csv", reduced_map());
  ASSERT_FALSE(latin);
  EXPECT_THAT(latin.error().message, HasSubstr("got '1\\xB55'"));
  EXPECT_TRUE(terminal_safe(latin.error().message)) << latin.error().message;
}

// ---- Units written in the header (docs/analysis.md, "Units") --------------------------------

// The example mapping says stress_unit = "kPa"; a column whose header names another unit is read
// in that unit.

ColumnMap example_mapping_with_p() {
  ColumnMap m = example_mapping();
  m.u.clear();
  m.cell.clear();
  EXPECT_TRUE(apply_mapping(m, "p=p'"));
  return m;
}

TEST(LabUnits, HeaderUnitWinsOverTheMappingsUnitKey) {
  const ColumnMap m = example_mapping();
  ASSERT_EQ(m.stress_unit, "kPa");
  const auto p = write("mpa.csv",
                       "Axial strain (%),Deviator stress (MPa),Pore pressure [kPa],Cell pressure (kpa)\n"
                       "0,0,100,500\n1,0.15,160,500\n2,0.21,190,500\n3,0.22,200,500\n");
  auto r = read_lab_csv(p, m);
  ASSERT_TRUE(r) << r.error().message;
  const auto& c = r->curve;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.q[1], 0.15 * 1e6);  // MPa, not kPa: the old reader gave 150 Pa
  EXPECT_EQ(c.q[3], 0.22 * 1e6);
  EXPECT_EQ(c.p[1], 500 * 1e3 - 160 * 1e3 + c.q[1] / 3.0);  // [kPa] brackets and "kpa" read as kPa
  std::string all;
  for (const auto& w : r->warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr(p.string() + ":1: column 2 ('Deviator stress (MPa)') read in MPa as its header says, "
                                          "not in the mapping's stress_unit = kPa"));
}

TEST(LabUnits, PsiAndPercentFromTheHeader) {
  ColumnMap m;
  for (auto kv : {"eps_a=Axial strain", "q=Deviator stress", "p=p'", "strain_unit=fraction", "stress_unit=kPa"})
    ASSERT_TRUE(apply_mapping(m, kv));
  auto r = read_lab_csv(
      write("psi.csv", "Axial strain [%],Deviator stress (psi),p' (PSI)\n0,0,58\n1,20,64.7\n2,29,67.7\n"), m);
  ASSERT_TRUE(r) << r.error().message;
  const double psi = 4.4482216152605 / (0.0254 * 0.0254);
  EXPECT_NEAR(psi, 6894.757293168361, 1e-9);
  EXPECT_EQ(r->curve.eps_a[1], 0.01);  // the header's %, not the mapping's fraction
  EXPECT_EQ(r->curve.q[1], 20 * psi);
  EXPECT_EQ(r->curve.p[2], 67.7 * psi);
}

TEST(LabUnits, UnknownUnitIsAnErrorNamingFileColumnAndUnit) {
  const auto p = write("unk.csv", "Axial strain (%),Deviator stress (kPaa),p' (kPa)\n0,0,400\n1,150,380\n2,210,350\n");
  auto r = read_lab_csv(p, example_mapping_with_p());
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message,
              HasSubstr(p.string() + ":1: column 2 ('Deviator stress (kPaa)'): unknown unit 'kPaa'"));
  EXPECT_THAT(r.error().message, HasSubstr("expected a stress unit (Pa, kPa, MPa"));
  // A unit of the wrong kind says which kind it is.
  auto len = read_lab_csv(write("len.csv", "Axial strain (mm),Deviator stress (kPa),p' (kPa)\n0,0,400\n1,1,1\n2,2,2\n"),
                          example_mapping_with_p());
  ASSERT_FALSE(len);
  EXPECT_THAT(len.error().message,
              HasSubstr("column 1 ('Axial strain (mm)'): 'mm' is a length unit; expected a strain unit"));
  // The *_unit keys are checked when they are set.
  ColumnMap m;
  auto bad = apply_mapping(m, "stress_unit=kPaa");
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("mapping key 'stress_unit': unknown unit 'kPaa'"));
}

TEST(LabUnits, ForceUnitForAStressColumnNeedsAnAreaAndIsAnError) {
  const auto p = write("kn.csv", "Axial strain (%),Deviator stress (kN),p' (kPa)\n0,0,400\n1,1.2,380\n2,1.6,350\n");
  auto r = read_lab_csv(p, example_mapping_with_p());
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr(p.string() + ":1: column 2 ('Deviator stress (kN)'): 'kN' is a force unit"));
  EXPECT_THAT(r.error().message, HasSubstr("area"));
  EXPECT_THAT(r.error().message, HasSubstr("raw=true"));
  for (const char* unit : {"N", "lbf"}) {
    auto f = read_lab_csv(
        write("f.csv", fmt::format("Axial strain (%),Deviator stress ({}),p' (kPa)\n0,0,400\n1,1,1\n2,2,2\n", unit)),
        example_mapping_with_p());
    ASSERT_FALSE(f) << unit;
    EXPECT_THAT(f.error().message, HasSubstr(fmt::format("'{}' is a force unit", unit)));
  }
  ColumnMap m;
  auto key = apply_mapping(m, "stress_unit=kN");
  ASSERT_FALSE(key);
  EXPECT_THAT(key.error().message, HasSubstr("mapping key 'stress_unit': 'kN' is a force unit"));
  // In raw mode a load in kN is what it should be: divided by the area-corrected section.
  ColumnMap raw;
  for (auto kv : {"raw=true", "load=Load", "disp=Disp", "cell=Cell", "u=Pore", "h0_mm=200", "d0_mm=100"})
    ASSERT_TRUE(apply_mapping(raw, kv));
  auto ok = read_lab_csv(
      write("rawkn.csv", "Load (kN),Disp (mm),Cell (kPa),Pore (kPa)\n0,0,600,200\n1,2,600,210\n2,4,600,220\n"), raw);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_NEAR(ok->curve.q[1], 1e3 / (M_PI * 0.1 * 0.1 / 4) * (1 - 0.01), 1e-6);
}

TEST(Gdslab, UnitsFromTheHeaderAndUnknownUnitsAreErrors) {
  auto with = [](const char* from, const char* to) {
    std::string t = gds_text();
    t.replace(t.find(from), std::strlen(from), to);
    return t;
  };
  auto kpa = parse_gdslab(gds_text(), "k.gds");
  ASSERT_TRUE(kpa) << kpa.error().message;
  // The same numbers labelled psi are psi (the old reader fell back to kPa for any unit it did
  // not know).
  auto psi = parse_gdslab(with("\"Deviator Stress (kPa)\"", "\"Deviator Stress (psi)\""), "p.gds");
  ASSERT_TRUE(psi) << psi.error().message;
  const double f = 4.4482216152605 / (0.0254 * 0.0254) / 1e3;
  for (std::size_t i = 0; i < kpa->curve.size(); ++i)
    EXPECT_NEAR(psi->curve.q[i], kpa->curve.q[i] * f, 1e-9 * 3e5) << i;
  auto unk = parse_gdslab(with("\"Deviator Stress (kPa)\"", "\"Deviator Stress (kPaa)\""), "u.gds");
  ASSERT_FALSE(unk);
  EXPECT_THAT(unk.error().message, HasSubstr("u.gds:5: column 8 ('Deviator Stress (kPaa)'): unknown unit 'kPaa'"));
  auto kn = parse_gdslab(with("\"Deviator Stress (kPa)\"", "\"Deviator Stress (kN)\""), "n.gds");
  ASSERT_FALSE(kn);
  EXPECT_THAT(kn.error().message, HasSubstr("n.gds:5: column 8 ('Deviator Stress (kN)'): 'kN' is a force unit"));
}

std::string history_text(int n, bool gap_in_optional = false) {
  std::string s;
  for (const auto& c : history_columns()) s += (s.empty() ? "" : ",") + c;
  s += "\n";
  for (int i = 0; i < n; ++i) {
    const double ea = 0.001 * i, q = 500 * ea / (0.01 + ea), p = 400 - 50 * ea / (0.01 + ea) + q / 3;
    s += fmt::format("{},{},0,{},{},{},{},{},{},{},0.66,4.5,1e-3,1e-4,1e-4,1e-6,{},{},0.02,{},{},0.6\n", 1e-3 * i, ea,
                     ea, 400 + q * 2 / 3, 400 - q / 3, 400 - q / 3, q, p, 400 - p + q / 3,
                     gap_in_optional && i == 3 ? std::string() : fmt::format("{}", q * 1.01), p, q * 0.98, p * 1.01);
  }
  return s;
}

TEST(History, ReadsColumnsAndSummaryFacts) {
  const fs::path dir = temp_dir() / "run1";
  write("run1/history.csv", history_text(50));
  write("run1/summary.json",
        R"({"schema":"grainlab.summary/1","test":{"name":"test2","loading":"CIUC","p0_kPa":400},)"
        R"("specimen":{"e0":0.66,"n_spheres":2429,"grading":{"cu":1.1}}})");
  auto r = read_run(dir);
  ASSERT_TRUE(r) << r.error().message;
  const auto& c = r->read.curve;
  EXPECT_EQ(c.name, "test2");
  EXPECT_EQ(c.loading, analysis::Loading::Undrained);
  EXPECT_DOUBLE_EQ(c.cu, 1.1);
  EXPECT_DOUBLE_EQ(c.e0, 0.66);
  EXPECT_DOUBLE_EQ(c.p0, 400e3);
  EXPECT_EQ(c.size(), 50u);
  EXPECT_EQ(c.e.size(), 50u);
  EXPECT_EQ(r->columns.size(), history_columns().size());
  EXPECT_NEAR(c.q[10], 500e3 * 0.01 / 0.02, 1e-6);
}

TEST(History, MissingRequiredColumnAndBadSummary) {
  auto m = parse_history("t_s,eps_a,q_kPa\n0,0,0\n", "h.csv");
  ASSERT_FALSE(m);
  EXPECT_THAT(m.error().message, HasSubstr("h.csv:1: missing column 'eps_v'"));
  write("run2/history.csv", history_text(10));
  write("run2/summary.json", R"({"test":{"loading":"CIUX"}})");
  auto b = read_run(temp_dir() / "run2");
  ASSERT_FALSE(b);
  EXPECT_THAT(b.error().message, HasSubstr("key '/test/loading'"));
  write("run3/history.csv", history_text(10));
  write("run3/summary.json", R"({"specimen":{"e0":"loose"}})");
  auto e = read_run(temp_dir() / "run3");
  ASSERT_FALSE(e);
  EXPECT_THAT(e.error().message, HasSubstr("key '/specimen/e0': expected a number"));
}

TEST(History, GapInOptionalColumnDropsTheColumnNotTheRow) {
  auto r = parse_history(history_text(10, true), "h.csv");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->read.curve.size(), 10u);
  EXPECT_EQ(r->columns.count("q_lw_kPa"), 0u);
  ASSERT_FALSE(r->read.warnings.empty());
  EXPECT_THAT(r->read.warnings.back(), HasSubstr("'q_lw_kPa' has 1 empty cells"));
}

TEST(ReadTest, DetectsTheFormat) {
  InputOptions o;
  auto h = read_test(write("run4/history.csv", history_text(10)), o);
  ASSERT_TRUE(h) << h.error().message;
  EXPECT_EQ(h->read.format, "history");
  auto g = read_test(write("x.gds", gds_text()), o);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_EQ(g->read.format, "gdslab");
  auto plain = read_test(write("plain.csv", "a,b\n1,2\n"), o);
  ASSERT_FALSE(plain);
  EXPECT_THAT(plain.error().message, HasSubstr("give a column mapping"));
}

}  // namespace
}  // namespace grainlab::labdata
