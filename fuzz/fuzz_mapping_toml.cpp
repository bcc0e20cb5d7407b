// libFuzzer target: the TOML column-mapping reader (toml++ parse, then key validation).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "labdata/lab_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)grainlab::labdata::parse_mapping_toml(text, "fuzz.toml");
  return 0;
}
