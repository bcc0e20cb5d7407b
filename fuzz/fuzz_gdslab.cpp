// libFuzzer target: the GDSLAB export reader (reduced and raw modes, stage choice) and the
// analysis of the curves it accepts. The first byte chooses mode and stage; the rest is the file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "analysis/results.hpp"
#include "labdata/gdslab.hpp"

using namespace grainlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  labdata::GdsOptions o;
  o.raw = mode & 1;
  o.stage = (mode >> 1) & 3 ? static_cast<int>((mode >> 1) & 3) : -1;
  if (mode & 8) o.h0 = 0.2, o.d0 = 0.1;
  (void)labdata::looks_like_gdslab(text);
  auto r = labdata::parse_gdslab(text, "fuzz.gds", o);
  if (r) (void)analysis::analyze(r->curve);
  return 0;
}
