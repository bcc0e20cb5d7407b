// libFuzzer target: the CSV/TSV tokenizer, the mapped lab-CSV reader (reduced and raw modes),
// the history.csv reader, and the analysis of whatever curve they accept.
// The first byte chooses the mode; the rest is the file text.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "analysis/results.hpp"
#include "labdata/history.hpp"

using namespace grainlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  labdata::ColumnMap m;
  if (mode & 1) {
    m.raw = true;
    m.load = "load";
    m.disp = "disp";
    m.cell = "cell";
    m.u = "u";
    if (mode & 2) m.vol = "vol";
    m.h0 = 0.2;
    m.d0 = 0.1;
  } else {
    m.eps_a = "eps_a";
    m.q = "q";
    if (mode & 2) m.p = "p";
    else m.u = "u", m.cell = "cell";
    if (mode & 4) m.eps_v = "eps_v";
    if (mode & 8) m.du = "du", m.p0 = 4e5;
  }
  if (mode & 16) m.delimiter = '\t';
  if (mode & 32) {
    auto h = labdata::parse_history(text, "fuzz.csv");
    if (h) (void)analysis::analyze(h->read.curve);
    return 0;
  }
  auto r = labdata::parse_lab_csv(text, "fuzz.csv", m);
  if (r) (void)analysis::analyze(r->curve);
  return 0;
}
